#include "image/module_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "spindle/error.h"

namespace fs = std::filesystem;

namespace spindle::modules {

namespace {

std::vector<fs::path> folders() {
  std::vector<fs::path> dirs;
  if (const char* dir = std::getenv(kDirVariable); dir && *dir) dirs.emplace_back(dir);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path());
    dirs.push_back((exe.parent_path() / ".." / "lib" / "spindle").lexically_normal());
  }
  return dirs;
}

struct Loaded {
  const void* table = nullptr;
  std::string why;  // when it could not be loaded
};

std::mutex mutex;
std::map<std::string, Loaded> modules;  // by file name; guarded by mutex

Loaded tryLoad(const char* fileName, const char* entryPoint, int abiVersion, size_t tableSize) {
  Loaded result;
  for (const fs::path& dir : folders()) {
    const std::string path = (dir / fileName).string();
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      result.why += (result.why.empty() ? "" : "; ") + path + ": no such file";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      result.why += (result.why.empty() ? "" : "; ") + std::string(dlerror());
      continue;
    }
    using Entry = const ModuleHeader* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, entryPoint));
    const ModuleHeader* header = entry ? entry() : nullptr;
    if (!header || header->abiVersion != abiVersion || std::string(header->spindleVersion) != SPINDLE_VERSION ||
        header->tableSize != tableSize) {
      result.why += (result.why.empty() ? "" : "; ") + path + ": built from other Spindle sources (rebuild both)";
      dlclose(handle);
      continue;
    }
    result.table = header;  // kept loaded for the life of the process
    result.why.clear();
    return result;
  }
  return result;
}

[[noreturn]] void missing(const char* fileName, const char* purpose, const std::string& why) {
  throw ModuleError(std::string("cannot load Spindle's module ") + fileName + " (" + purpose + "): " + why +
                    ". It is built beside the spindle executable and installed in ../lib/spindle/ beside it; " +
                    kDirVariable + " names another folder to look in first");
}

}  // namespace

const void* load(const char* fileName, const char* entryPoint, int abiVersion, size_t tableSize, const char* purpose) {
  std::lock_guard lock(mutex);
  auto it = modules.find(fileName);
  if (it == modules.end()) it = modules.emplace(fileName, tryLoad(fileName, entryPoint, abiVersion, tableSize)).first;
  if (!it->second.table) missing(fileName, purpose, it->second.why);
  return it->second.table;
}

void requirePresent(const char* fileName, const char* purpose) {
  std::string why;
  for (const fs::path& dir : folders()) {
    const std::string path = (dir / fileName).string();
    std::error_code ec;
    if (fs::exists(path, ec)) return;
    why += (why.empty() ? "" : "; ") + path + ": no such file";
  }
  missing(fileName, purpose, why);
}

void rethrow(const ModuleStatus& s) {
  switch (s.kind) {
    case ModuleStatus::Ok: return;
    case ModuleStatus::Input: throw InputError(s.message);
    case ModuleStatus::Resource: throw ResourceError(s.message);
    case ModuleStatus::Io: throw IoError(s.message, s.errorNumber);
    case ModuleStatus::Render: break;
  }
  throw RenderError(s.message);
}

}  // namespace spindle::modules
