#pragma once
// Frames told in the order of the frame list, the moment each one's file is in place:
// the writer thread that renamed it tells it, and a frame's news waits only for the frames
// before it (a skipped frame's too), so progress lines never lag a frame behind and never
// go back. It also keeps what the run ends with: counts, the stats records, the worst
// failure and its reason.
#include <mutex>
#include <string>
#include <vector>

#include "cli/progress.h"
#include "spindle/error.h"
#include "spindle/trace/renderer.h"

namespace spindle::cli {

struct FrameOutcome {
  enum class Kind { Rendered, Skipped, Failed } kind = Kind::Rendered;
  int frame = 0;
  std::vector<std::string> paths;
  FrameStats stats;               // Rendered
  std::string error;              // Failed: why
  FailureKind failure = FailureKind::Permanent;
};

struct FrameRecord {
  int frame;
  std::string status;  // rendered, skipped, failed
  double seconds = 0, raysPerSecond = 0;
};

class FrameReport {
 public:
  FrameReport(Progress& progress, ProgressMode mode, size_t frames);

  /// Tells `outcome`, the frame at `slot` of the list, once every slot before it is told.
  /// Any thread.
  void post(size_t slot, FrameOutcome outcome);

  /// A failure that a run elsewhere or later could fix has been told (the run stops).
  bool retryRequested() const;

  struct Totals {
    int rendered = 0, skipped = 0, failed = 0;
    bool badInput = false, permanent = false, retry = false;
    std::string firstFailure;  // "frame 3: ..." of the first failure told
    std::vector<FrameRecord> records;
  };
  Totals totals() const;

 private:
  void tell(const FrameOutcome& o);  // with mutex_ held
  Progress& progress_;
  ProgressMode mode_;
  mutable std::mutex mutex_;
  std::vector<FrameOutcome> waiting_;
  std::vector<bool> posted_;
  size_t next_ = 0;
  Totals totals_;
};

}  // namespace spindle::cli
