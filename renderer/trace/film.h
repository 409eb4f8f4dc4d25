#pragma once
// The film of one 4x4 block: per pixel (one lane each), the sum of its samples' radiance,
// the coverage and the passes of what its camera rays hit (each by its rule in the passes
// table, spindle/scene/passes.h), when it may stop taking samples (adaptive sampling),
// and the write of its pixels into the frame. Compiled once per instruction set, as the
// integrators are.
#include <array>

#include "trace/camera_rays.h"
#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

/// Where each pass's components start in FilmBlock's per-lane values (the table's order).
constexpr std::array<int, kPassCount + 1> kPassOffsets = [] {
  std::array<int, kPassCount + 1> offsets{};
  for (int p = 0; p < kPassCount; ++p) offsets[static_cast<size_t>(p) + 1] = offsets[static_cast<size_t>(p)] + kPasses[static_cast<size_t>(p)].components;
  return offsets;
}();
constexpr int kPassFloats = kPassOffsets[kPassCount];

class FilmBlock {
 public:
  FilmBlock(const TracerScene& s, const FrameData& f, const PixelBlock& pixels);

  /// Whether no pixel of the block takes another sample (adaptive sampling stopped them
  /// all; never without it).
  bool done() const;
  /// Leaves the pixels that take no more samples (or lie past the frame's edge) out of
  /// the camera's packet.
  void leaveOutDone(RayPacket& camera) const;
  /// What the camera rays of a sample hit: their coverage and, when asked for, passes.
  /// (Inline, its rare parts out of line: called for every camera packet, it had cost a
  /// stack frame aligned for Cryptomatte's arrays each time.)
  void addCameraHits(const HitPacket& __restrict hits, const SurfacePacket& __restrict sp) {
    if (cryptomatte_) addCryptomatte(sp);
    if (s_.passes.anyOfSurfaces()) return addSurfacePasses(hits, sp);
    for (int i = 0; i < N; ++i) coverage_[i] += sp.hit[i] ? 1 - sp.pass[i] : 0.0f;  // (a cut-out covers its opacity)
  }
  /// Sample `sample`'s radiance (0 in the lanes that took none); under adaptive sampling,
  /// which pixels may stop.
  void addSample(int sample, const float (*__restrict radiance)[N]);
  /// The block's pixels: the means of their samples, their passes.
  void writeTo(Framebuffer& fb) const;
  // (What the lane loops read is __restrict: they write the film, and vectorise only
  // when the compiler knows that the two do not overlap.)

 private:
  /// Pass `p`'s value at lane i's camera hit (z: its camera depth) into out.
  void produce(Pass p, const HitPacket& hits, const SurfacePacket& sp, int i, float z, float* out) const;
  /// Where lane i's surface point moves on screen from this frame's time to the frame
  /// whose transforms are `objectThen` and `ndcThen`, in pixels (+u right, +v up).
  void screenMotion(const HitPacket& hits, const SurfacePacket& sp, int i, const std::vector<Mat4>& objectThen, const Mat4& ndcThen,
                    float& u, float& v) const;
  /// addCameraHits where some pass reads the surfaces: the coverage and the passes.
  [[gnu::noinline]] void addSurfacePasses(const HitPacket& __restrict hits, const SurfacePacket& __restrict sp);
  [[gnu::noinline]] void addCryptomatte(const SurfacePacket& __restrict sp);
  template <bool kByObject>
  void addCryptomatteLayer(int k, const SurfacePacket& __restrict sp);
  void writeCryptomatte(Framebuffer& fb, int i, size_t p, float inv) const;

  const TracerScene& s_;
  const FrameData& f_;
  const PixelBlock& pixels_;
  const bool adaptive_;
  alignas(64) float r_[N] = {}, g_[N] = {}, b_[N] = {}, coverage_[N] = {};
  alignas(64) float nearest_[N];          // the camera depth of the nearest hit so far
  alignas(64) float pass_[kPassFloats][N];  // per pass component: a sum (Mean) or a value (Nearest)
  // render.noise_threshold: the samples taken, whether done, the sums of the odd samples.
  int taken_[N];
  bool converged_[N];
  alignas(64) float oddR_[N] = {}, oddG_[N] = {}, oddB_[N] = {};
  // render.passes variance: per channel, the running mean and sum of squared deviations.
  alignas(64) float welfordMean_[3][N], welfordM2_[3][N];
  // render.cryptomatte: per layer, slot and pixel (lanes innermost, so that the common
  // case, a sample hitting the surface its pixel saw first, is one vector loop), the
  // surfaces (object or material indices) its camera samples hit and their summed
  // coverage, in the order first seen. Room for more than the 16 ranks a file may have,
  // so that ranking only drops ids past them; a pixel's surfaces beyond the room are not
  // counted (its mattes then sum to less than alpha).
  static constexpr int kCryptomatteSlots = 24;
  const bool cryptomatte_;
  alignas(64) std::int32_t cryptoSurface_[kCryptomatteKinds][kCryptomatteSlots][N];
  alignas(64) float cryptoCoverage_[kCryptomatteKinds][kCryptomatteSlots][N];
  alignas(64) std::int32_t cryptoCount_[kCryptomatteKinds][N];
};

}  // namespace spindle::SPINDLE_KERNEL_NS
