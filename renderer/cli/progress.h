#pragma once
// Progress for people and for farm managers: a bar on a terminal, plain lines
// otherwise ("Progress: 40%", Deadline-style), OpenJD's "openjd_progress:", or one
// JSON object per event. Every line is flushed as it is written.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "spindle/sequence/sequence.h"

namespace spindle::cli {


enum class ProgressMode { Auto, Bar, Plain, Json, OpenJd, None };

class Progress {
 public:
  /// Progress goes to `out` (stdout, or the --progress-file); stderrLine to stderr.
  Progress(ProgressMode mode, int totalFrames, std::FILE* out = stdout);
  void start(const std::string& scene, int threads, double buildSeconds);
  void frameDone(const FrameRecord& r);  ///< a rendered frame, its files in place
  void frameSkipped(int frame, const std::vector<std::string>& paths);
  void error(int frame, const std::string& message);  // frame 0: not about one frame
  /// A line for stderr (a frame's timing, an ERROR) that must not land on the bar's
  /// line: on a terminal the bar is cleared first and drawn again below it.
  void stderrLine(const std::string& line);
  /// The run's end; `why` (empty when all went well) is what the last stderr line says:
  /// JSON's `message`, and OpenJD's `openjd_fail: <why>` when frames failed.
  /// `failedAfterFrames`: the run failed after its frames (--preview): OpenJD hears it too.
  void end(int exitCode, int rendered, int skipped, int failed, const std::string& why = "", bool failedAfterFrames = false);
  /// --dry-run: what would happen to one output file (state: render, overwrite,
  /// skip (exists), error (exists)); `frame N PATH STATE` lines, or JSON events. An
  /// overwrite under --skip-existing says what it replaces: `(stale: why)`, or JSON's
  /// "replaces".
  void planned(int frame, const std::string& path, const std::string& state, const std::string& replaces = "");
  /// --dry-run's last line in JSON: the exit code the real run would have, and how many
  /// frames it would render, skip and fail ("rendered" as in the real run's end), and
  /// the memory a task of it needs at its peak (`memory_mib`, rounded up).
  void plannedEnd(int exitCode, int render, int skip, int failed, std::uint64_t memoryBytes);

 private:
  void advance();
  void bar();
  ProgressMode mode_;
  int total_;
  int done_ = 0;
  bool barOnLine_ = false;  // a bar without its newline is on the terminal's last line
  std::chrono::steady_clock::time_point start_;
  std::FILE* out_;
};

}  // namespace spindle::cli
