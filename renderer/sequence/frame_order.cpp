#include "sequence/frame_order.h"

namespace spindle {

FrameOrder::FrameOrder(SequenceObserver& observer, size_t frames) : observer_(observer), waiting_(frames), posted_(frames, false) {}

void FrameOrder::post(size_t slot, FrameRecord record) {
  std::lock_guard lock(mutex_);
  waiting_[slot] = std::move(record);
  posted_[slot] = true;
  for (; next_ < posted_.size() && posted_[next_]; ++next_) {
    const FrameRecord& r = waiting_[next_];
    observer_.frameEnded(r);
    switch (r.status) {
      case FrameRecord::Status::Rendered: ++totals_.rendered; break;
      case FrameRecord::Status::Skipped: ++totals_.skipped; break;
      case FrameRecord::Status::Failed:
        ++totals_.failed;
        if (totals_.firstFailure.empty()) totals_.firstFailure = "frame " + std::to_string(r.frame) + ": " + r.error;
        (r.failure == FailureKind::BadInput   ? totals_.badInput
         : r.failure == FailureKind::Retry    ? totals_.retry
         : r.failure == FailureKind::TooSmall ? totals_.tooSmall
                                              : totals_.permanent) = true;
        break;
    }
    totals_.records.push_back(r);
  }
}

bool FrameOrder::retryRequested() const {
  std::lock_guard lock(mutex_);
  return totals_.retry || totals_.tooSmall;
}

FrameOrder::Totals FrameOrder::totals() const {
  std::lock_guard lock(mutex_);
  return totals_;
}

}  // namespace spindle
