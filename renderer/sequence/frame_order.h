#pragma once
// Frames told in the order of the plan, the moment each one's file is in place: the
// writer thread that renamed it posts it, and a frame's news waits only for the frames
// before it (a skipped one's too), so progress never lags a frame behind and never goes
// back. It keeps what the run ends with: the records, counts and the worst failure.
#include <mutex>
#include <string>
#include <vector>

#include "spindle/sequence/sequence.h"

namespace spindle {

class FrameOrder {
 public:
  FrameOrder(SequenceObserver& observer, size_t frames);

  /// Tells `record`, the frame at `slot` of the plan, once every slot before it is told.
  /// Any thread.
  void post(size_t slot, FrameRecord record);

  /// A failure that a run elsewhere or later could fix has been told: the run stops.
  bool retryRequested() const;

  struct Totals {
    int rendered = 0, skipped = 0, failed = 0;
    bool badInput = false, permanent = false, retry = false, tooSmall = false;
    std::string firstFailure;  ///< "frame 3: ..." of the first failure told
    std::vector<FrameRecord> records;
  };
  Totals totals() const;

 private:
  SequenceObserver& observer_;
  mutable std::mutex mutex_;
  std::vector<FrameRecord> waiting_;
  std::vector<bool> posted_;
  size_t next_ = 0;
  Totals totals_;
};

}  // namespace spindle
