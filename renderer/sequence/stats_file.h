#pragma once
// --stats FILE.json: per-frame seconds and rays/s (a failed frame's error, a replaced
// frame's reason), the build, the kernels, the peak memory and which task and attempt
// ran (the scheduler's ids), written when the run ends (whole or not at all,
// atomic_file.h); and read back by `spindle check --stats-dir` for the job report.
#include <optional>
#include <string>
#include <vector>

#include "spindle/sequence/sequence.h"
#include "spindle/trace/renderer.h"

namespace spindle {

struct RunSummary {
  std::string scene;
  int threads = 0;
  std::string shadingIsa;
  double buildSeconds = 0;
  int exitCode = 0;
  AssetStats assets;  ///< the textures' and the environment's cost (written when the scene has them)
  std::optional<int> taskIndex;  ///< --task-index
  std::string error;             ///< why the run ended before its frames (exit 78, say); empty: it did not
};

/// Throws IoError (with the system's error number) or RenderError when it cannot be written.
/// The file's "task" object: the task index, and from the environment the attempt
/// (SLURM_RESTART_COUNT, else 0), the job (SLURM_ARRAY_JOB_ID or SLURM_JOB_ID) and the host.
void writeStatsFile(const std::string& path, const RunSummary& run, const std::vector<FrameRecord>& records);

/// One frame of a stats file read back.
struct StatsFrame {
  int frame = 0;
  std::string status;  ///< rendered, skipped, failed
  double seconds = 0;
  std::string error, replaced;
};
struct StatsFileContents {
  std::string path;
  int threads = 0, exitCode = 0;
  std::optional<int> task;
  int attempt = 0;
  std::string job, host;
  std::string error;  ///< the run's own failure before any frame, if any
  std::vector<StatsFrame> frames;
};

/// Every `*.json` stats file in `folder`, in name order; a file that does not read as one
/// is left out and named in `skipped`. Throws InputError when the folder cannot be listed.
std::vector<StatsFileContents> readStatsFolder(const std::string& folder, std::vector<std::string>& skipped);

}  // namespace spindle
