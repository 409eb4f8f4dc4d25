#pragma once
/// What this process may use: its CPUs (the affinity mask) and its memory (ulimit -v, the
/// cgroup's limit), for the thread count and for messages that say why memory ran out.
#include <cstdint>
#include <string>

namespace spindle {

/// The CPUs this process may run on (sched_getaffinity), at least 1.
int availableCpus();

/// The limits a farm task may have hit rather than the machine's memory, as
/// "; this process may map at most 3.00 GiB (ulimit -v)" and "; its cgroup allows ..."
/// (memory.max: Slurm --mem, systemd, containers); empty when neither is set.
std::string memoryLimitsNote();

/// "4.00 GiB", or "3.5 MiB" below one GiB (a small frame's buffers are not "0.00 GiB").
std::string memorySizeText(std::uint64_t bytes);

}  // namespace spindle
