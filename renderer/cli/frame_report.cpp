#include "cli/frame_report.h"

#include <cstdio>

namespace spindle::cli {

FrameReport::FrameReport(Progress& progress, ProgressMode mode, size_t frames)
    : progress_(progress), mode_(mode), waiting_(frames), posted_(frames, false) {}

void FrameReport::post(size_t slot, FrameOutcome outcome) {
  std::lock_guard lock(mutex_);
  waiting_[slot] = std::move(outcome);
  posted_[slot] = true;
  for (; next_ < posted_.size() && posted_[next_]; ++next_) tell(waiting_[next_]);
}

void FrameReport::tell(const FrameOutcome& o) {
  switch (o.kind) {
    case FrameOutcome::Kind::Rendered: {
      const double seconds = o.stats.seconds;
      const double rps = seconds > 0 ? static_cast<double>(o.stats.rays()) / seconds : 0;
      if (mode_ != ProgressMode::None) {  // none: errors only
        std::string where;
        for (const std::string& p : o.paths) where += (where.empty() ? "" : ", ") + p;
        std::fprintf(stderr, "frame %d: %.3f s, %.2f Mrays/s, %s\n", o.frame, seconds, rps / 1e6, where.c_str());
        std::fflush(stderr);
      }
      progress_.frameDone({o.frame, o.paths, seconds, rps});
      totals_.records.push_back({o.frame, "rendered", seconds, rps});
      ++totals_.rendered;
      break;
    }
    case FrameOutcome::Kind::Skipped:
      progress_.frameSkipped(o.frame, o.paths);
      totals_.records.push_back({o.frame, "skipped"});
      ++totals_.skipped;
      break;
    case FrameOutcome::Kind::Failed: {
      const std::string msg = "frame " + std::to_string(o.frame) + ": " + o.error;
      std::fprintf(stderr, "ERROR: %s\n", msg.c_str());
      std::fflush(stderr);
      progress_.error(o.frame, o.error);  // the event names the frame itself
      totals_.records.push_back({o.frame, "failed"});
      ++totals_.failed;
      if (totals_.firstFailure.empty()) totals_.firstFailure = msg;
      (o.failure == FailureKind::BadInput ? totals_.badInput : o.failure == FailureKind::Retry ? totals_.retry : totals_.permanent) =
          true;
      break;
    }
  }
}

bool FrameReport::retryRequested() const {
  std::lock_guard lock(mutex_);
  return totals_.retry;
}

FrameReport::Totals FrameReport::totals() const {
  std::lock_guard lock(mutex_);
  return totals_;
}

}  // namespace spindle::cli
