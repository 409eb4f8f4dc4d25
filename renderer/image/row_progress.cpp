#include "spindle/image/row_progress.h"

#include <algorithm>

namespace spindle {

void RowProgress::advance(int rows) {
  {
    std::lock_guard lock(mutex_);
    if (rows <= ready_) return;
    ready_ = std::min(rows, height_);
  }
  changed_.notify_all();
}

void RowProgress::abandon() {
  {
    std::lock_guard lock(mutex_);
    abandoned_ = true;
  }
  changed_.notify_all();
}

int RowProgress::ready() {
  std::lock_guard lock(mutex_);
  return ready_;
}

bool RowProgress::waitFor(int rows) {
  std::unique_lock lock(mutex_);
  rows = std::min(rows, height_);
  changed_.wait(lock, [&] { return ready_ >= rows || abandoned_; });
  return ready_ >= rows;
}

}  // namespace spindle
