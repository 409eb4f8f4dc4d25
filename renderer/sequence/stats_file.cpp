#include "sequence/stats_file.h"

#include <sys/resource.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "spindle/support/atomic_file.h"
#include "support/json.h"

namespace spindle {

namespace {

long peakRssKiB() {
  struct rusage ru = {};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

}  // namespace

void writeStatsFile(const std::string& path, const RunSummary& run, const std::vector<FrameRecord>& records) {
  std::string out = "{\n  \"scene\": " + json::string(run.scene) + ",\n  \"threads\": " + std::to_string(run.threads) +
                    ",\n  \"shading_isa\": " + json::string(run.shadingIsa) +
                    ",\n  \"build_seconds\": " + json::number(run.buildSeconds) + ",\n  \"exit_code\": " + std::to_string(run.exitCode) +
                    ",\n  \"peak_rss_kib\": " + std::to_string(peakRssKiB()) + ",\n  \"frames\": [";
  for (size_t i = 0; i < records.size(); ++i) {
    const FrameRecord& r = records[i];
    const bool rendered = r.status == FrameRecord::Status::Rendered;
    out += std::string(i ? "," : "") + "\n    {\"frame\": " + std::to_string(r.frame) + ", \"status\": " + json::string(statusName(r.status)) +
           ", \"seconds\": " + json::number(rendered ? r.stats.seconds : 0) +
           ", \"rays_per_second\": " + json::number(rendered ? r.raysPerSecond() : 0) + "}";
  }
  out += "\n  ]\n}\n";
  writeTextAtomically(path, out);
}

}  // namespace spindle
