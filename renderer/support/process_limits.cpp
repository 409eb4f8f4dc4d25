#include "spindle/support/process_limits.h"

#include <sched.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

namespace spindle {

int availableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return 1;
}

std::string memorySizeText(std::uint64_t bytes) {
  char buf[32];
  if (bytes < (std::uint64_t{1} << 20)) std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(bytes) / 1024.0);
  else if (bytes < (std::uint64_t{1} << 30)) std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  else std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

namespace {

/// A "Vm...:" line of /proc/self/status, in bytes (0 when absent).
std::uint64_t statusBytes(const char* key) {
  std::ifstream status("/proc/self/status");
  const std::string prefix = std::string(key) + ":";
  for (std::string line; std::getline(status, line);)
    if (line.rfind(prefix, 0) == 0) return std::strtoull(line.c_str() + prefix.size(), nullptr, 10) * 1024;
  return 0;
}

/// The cgroup memory limit files of this process (v2's memory.max, v1's limit_in_bytes).
std::vector<std::string> cgroupLimitFiles() {
  std::vector<std::string> files;
  std::ifstream cgroups("/proc/self/cgroup");
  for (std::string line; std::getline(cgroups, line);) {
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (controllers.empty()) files.push_back("/sys/fs/cgroup" + path + "/memory.max");
    else if (controllers.find("memory") != std::string::npos) files.push_back("/sys/fs/cgroup/memory" + path + "/memory.limit_in_bytes");
  }
  return files;
}

/// The limit in a cgroup's file, if it holds one (not "max", not v1's "no limit").
std::optional<std::uint64_t> cgroupLimit(const std::string& file) {
  std::ifstream limit(file);
  unsigned long long bytes = 0;
  if ((limit >> bytes) && bytes < (1ull << 60)) return bytes;
  return std::nullopt;
}

}  // namespace

std::optional<MemoryLimit> memoryLimit() {
  std::optional<MemoryLimit> best;
  auto consider = [&](MemoryLimit l) {
    if (!best || l.headroom() < best->headroom()) best = l;
  };
  struct rlimit as = {};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) consider({as.rlim_cur, statusBytes("VmSize"), "ulimit -v"});
  for (const std::string& file : cgroupLimitFiles())
    if (const std::optional<std::uint64_t> bytes = cgroupLimit(file)) consider({*bytes, statusBytes("VmRSS"), "the cgroup's limit (" + file + ")"});
  return best;
}

std::string memoryLimitsNote() {
  std::string out;
  struct rlimit as = {};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    out += "; this process may map at most " + memorySizeText(as.rlim_cur) + " (ulimit -v)";
    // What is mapped already (libraries, thread stacks, the scene) counts against it too.
    if (const std::uint64_t mapped = statusBytes("VmSize")) out += ", of which " + memorySizeText(mapped) + " is mapped now";
  }
  for (const std::string& file : cgroupLimitFiles())
    if (const std::optional<std::uint64_t> bytes = cgroupLimit(file)) out += "; its cgroup allows " + memorySizeText(*bytes) + " (" + file + ")";
  return out;
}

}  // namespace spindle
