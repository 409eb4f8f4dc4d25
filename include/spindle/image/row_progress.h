#pragma once
/// How far the frame being rendered has come: rows [0, ready) of its framebuffer are
/// final. The renderer advances it as bands of tiles finish, top to bottom; a writer
/// waits on it and encodes those rows while the rest of the frame renders, so that a
/// one-frame farm task does not pay for the whole encode after the render.
#include <condition_variable>
#include <mutex>

namespace spindle {

class RowProgress {
 public:
  explicit RowProgress(int height) : height_(height) {}

  /// Renderer: rows [0, rows) are final (calls may come from any thread, in any order).
  void advance(int rows);
  /// Renderer: the frame will not be finished (cancelled, or it failed).
  void abandon();

  /// Writer: blocks until rows [0, rows) are final; false when the frame was abandoned.
  bool waitFor(int rows);
  /// Writer: how many rows are final now.
  int ready();
  int height() const { return height_; }

 private:
  const int height_;
  std::mutex mutex_;
  std::condition_variable changed_;
  int ready_ = 0;
  bool abandoned_ = false;
};

/// Thrown by a writer whose frame was abandoned (writeImage with a RowProgress): no file
/// is left, and nothing is to be reported for it beyond what stopped the render.
struct FrameAbandoned {};

/// Writers: waits until rows [0, rows) of `progress` (if any) are final; throws
/// FrameAbandoned when they never will be.
inline void waitForRows(RowProgress* progress, int rows) {
  if (progress && !progress->waitFor(rows)) throw FrameAbandoned{};
}

}  // namespace spindle
