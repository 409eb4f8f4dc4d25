#pragma once
/// What this process may use: its CPUs (the affinity mask) and its memory (ulimit -v, the
/// cgroup's limit), for the thread count and for messages that say why memory ran out.
#include <cstdint>
#include <optional>
#include <string>

namespace spindle {

/// The CPUs this process may run on (sched_getaffinity), at least 1.
int availableCpus();

/// The limits a farm task may have hit rather than the machine's memory, as
/// "; this process may map at most 3.00 GiB (ulimit -v)" and "; its cgroup allows ..."
/// (memory.max: Slurm --mem, systemd, containers); empty when neither is set.
std::string memoryLimitsNote();

/// The tightest limit on this process's memory, and what of it is used now.
struct MemoryLimit {
  std::uint64_t bytes = 0;  ///< the limit
  std::uint64_t used = 0;   ///< what counts against it now (VmSize for ulimit -v, VmRSS for a cgroup)
  std::string what;         ///< "ulimit -v", "the cgroup's memory.max (/sys/fs/cgroup/...)"
  std::uint64_t headroom() const { return bytes > used ? bytes - used : 0; }
};
/// The limit with the least headroom; none when neither ulimit -v nor a cgroup limit is set.
std::optional<MemoryLimit> memoryLimit();

/// "4.00 GiB", or "3.5 MiB" below one GiB (a small frame's buffers are not "0.00 GiB").
std::string memorySizeText(std::uint64_t bytes);

}  // namespace spindle
