#pragma once
// --stats FILE.json: per-frame seconds and rays/s, the build, the kernels and the peak
// memory, written when the run ends (whole or not at all, atomic_file.h).
#include <string>
#include <vector>

#include "spindle/sequence/sequence.h"

namespace spindle {

struct RunSummary {
  std::string scene;
  int threads = 0;
  std::string shadingIsa;
  double buildSeconds = 0;
  int exitCode = 0;
};

/// Throws IoError (with the system's error number) or RenderError when it cannot be written.
void writeStatsFile(const std::string& path, const RunSummary& run, const std::vector<FrameRecord>& records);

}  // namespace spindle
