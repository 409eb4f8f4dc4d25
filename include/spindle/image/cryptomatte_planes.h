#pragma once
/// One Cryptomatte layer of a frame's pixels (render.cryptomatte): per rank, a plane of
/// (id bits, coverage) pairs, one pair a pixel, made when the film writes the first pixel
/// that has that many ids; a rank no pixel reached has no plane and holds zeros. Most
/// frames need two or three of the six ranks a layer declares (a pixel of one surface
/// has one id, an edge two, a corner three), so the memory, and the fresh pages a task
/// touches (slow on the farm's virtual machines: pixel_plane.h), are a third to a half
/// of the interleaved planes the layer's channels describe.
#include <array>
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>

#include "spindle/image/pixel_plane.h"

namespace spindle {

class CryptomattePlanes {
 public:
  static constexpr int kMaxRanks = 16;  // render.cryptomatte.levels' most

  CryptomattePlanes() = default;
  CryptomattePlanes(const CryptomattePlanes& other);
  CryptomattePlanes& operator=(const CryptomattePlanes& other);
  CryptomattePlanes(CryptomattePlanes&&) noexcept = default;
  CryptomattePlanes& operator=(CryptomattePlanes&&) noexcept = default;
  ~CryptomattePlanes();

  /// `ranks` ranks of `pixels` pixels, none made yet; 0 ranks: the layer is off.
  void reset(int ranks, size_t pixels);
  /// Every rank unmade again (for another render into the same framebuffer); touches
  /// nothing where none was made, so a writer may already hold a fresh layer.
  void clear();
  // (Always inlined where the kernels call them: a copy of their own, built for a wider
  // instruction set, must not stand in for the baseline's: tests/kernel_symbols.sh.)
  [[gnu::always_inline]] bool empty() const { return ranks_ == 0; }
  [[gnu::always_inline]] int ranks() const { return ranks_; }
  size_t pixels() const { return pixels_; }

  /// Rank r's pairs (2 floats a pixel), made (zeros) the first time; safe from several
  /// threads at once, each writing its own pixels.
  [[gnu::always_inline]] float* rank(int r) {
    float* p = state_->made[static_cast<size_t>(r)].load(std::memory_order_acquire);
    return p ? p : make(r);
  }
  /// Rank r's pairs, or null while no pixel has reached rank r. A writer that reads a
  /// row after the film has written it (RowProgress) sees every rank that row needs.
  const float* find(int r) const { return state_ ? state_->made[static_cast<size_t>(r)].load(std::memory_order_acquire) : nullptr; }

  /// Every rank, interleaved as the layer's channels hold them: 2 * ranks() floats a
  /// pixel, rank 0's id and coverage first (<layer>00.R G B A = ranks 0 and 1, ...).
  PixelPlane interleaved() const;

 private:
  struct State {
    std::mutex making;  // a rank's plane is made once
    std::array<PixelPlane, kMaxRanks> planes;
    std::array<std::atomic<float*>, kMaxRanks> made{};  // planes[r].data() once it holds zeros
  };
  float* make(int r);

  int ranks_ = 0;
  size_t pixels_ = 0;
  std::unique_ptr<State> state_;
};

}  // namespace spindle
