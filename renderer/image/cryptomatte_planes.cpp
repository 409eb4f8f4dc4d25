#include "spindle/image/cryptomatte_planes.h"

#include <mutex>
#include <stdexcept>

namespace spindle {

CryptomattePlanes::~CryptomattePlanes() = default;

CryptomattePlanes::CryptomattePlanes(const CryptomattePlanes& other) { *this = other; }

CryptomattePlanes& CryptomattePlanes::operator=(const CryptomattePlanes& other) {
  if (this == &other) return *this;
  reset(other.ranks_, other.pixels_);
  for (int r = 0; r < ranks_; ++r)
    if (const float* p = other.find(r)) std::copy(p, p + 2 * pixels_, rank(r));
  return *this;
}

void CryptomattePlanes::reset(int ranks, size_t pixels) {
  if (ranks < 0 || ranks > kMaxRanks) throw std::invalid_argument("CryptomattePlanes: ranks out of range");
  ranks_ = ranks, pixels_ = pixels;
  state_ = ranks > 0 ? std::make_unique<State>() : nullptr;
}

void CryptomattePlanes::clear() {
  if (!state_) return;
  for (int r = 0; r < ranks_; ++r) {
    std::atomic<float*>& made = state_->made[static_cast<size_t>(r)];
    if (!made.load(std::memory_order_acquire)) continue;
    std::lock_guard lock(state_->making);
    made.store(nullptr, std::memory_order_release);
    PixelPlane().swap(state_->planes[static_cast<size_t>(r)]);
  }
}

float* CryptomattePlanes::make(int r) {
  std::lock_guard lock(state_->making);
  std::atomic<float*>& made = state_->made[static_cast<size_t>(r)];
  if (float* p = made.load(std::memory_order_relaxed)) return p;
  PixelPlane& plane = state_->planes[static_cast<size_t>(r)];
  plane.assign(2 * pixels_, 0.0f);  // (bad_alloc goes to the film's caller, as any plane's)
  made.store(plane.data(), std::memory_order_release);
  return plane.data();
}

PixelPlane CryptomattePlanes::interleaved() const {
  const auto ranks = static_cast<size_t>(ranks_);
  PixelPlane all(2 * ranks * pixels_, 0.0f);
  for (size_t r = 0; r < ranks; ++r)
    if (const float* p = find(static_cast<int>(r)))
      for (size_t i = 0; i < pixels_; ++i) all[2 * ranks * i + 2 * r] = p[2 * i], all[2 * ranks * i + 2 * r + 1] = p[2 * i + 1];
  return all;
}

}  // namespace spindle
