#pragma once
// The camera's rays for one 4x4 block of pixels: for each sample, a 16-wide packet, one
// ray per pixel, through the pixel's jittered sample position, at the sample's shutter
// time (motion blur), from its point on the lens (depth of field). Compiled once per
// instruction set, as the integrators are.
#include <cstdint>

#include "trace/kernels.h"
#include "trace/lane_math.h"
#include "trace/ray_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

/// The pixels of a 4x4 block, one lane each: their index in the frame (-1 past its right
/// or bottom edge) and their key, the hash of (seed, frame, pixel) that every random
/// number of the pixel comes from.
struct PixelBlock {
  PixelBlock(const TracerScene& s, const FrameData& f, int bx, int by);
  int bx, by;
  int pixel[N];
  std::uint64_t key[N];
  bool anyOutside = false;  // a lane past the frame's edge (blocks at the right and bottom)
};

class CameraRays {
 public:
  CameraRays(const TracerScene& s, const FrameData& f, const PixelBlock& pixels);
  /// The rays of sample `sample` (of the scene's samples), one per lane.
  void generate(int sample, RayPacket& __restrict cam);

 private:
  // (The packet is __restrict: the lane loops read the camera's lanes and write it, and
  // vectorise only when the compiler knows that the two do not overlap.)
  void shutterTimes(int sample);
  void cameraAtLaneTimes();
  template <bool kLaneCamera>
  void pinholeRays(int sample, RayPacket& __restrict cam) const;
  void thinLens(int sample, RayPacket& __restrict cam) const;
  void setLaneCamera(int i, const CameraStep& c);

  const TracerScene& s_;
  const FrameData& f_;
  const PixelBlock& pixels_;
  CameraStep frameCamera_;
  bool lens_ = false, cameraMoves_ = false;
  float shiftX_[N], shiftY_[N], baseX_[N], baseY_[N];  // the pattern's per-pixel shift; the pixels' corners
  float timeShift_[N] = {};                            // motion blur: the shutter pattern's per-pixel shift...
  std::uint64_t timeRotation_[N] = {};                 // ... and rotation of the sample index
  // The camera per lane: the frame's, or (motion blur with a moving camera) interpolated
  // at each sample's shutter time. The same arithmetic either way.
  alignas(64) float cpx_[N], cpy_[N], cpz_[N], cfx_[N], cfy_[N], cfz_[N], crx_[N], cry_[N], crz_[N], cux_[N], cuy_[N], cuz_[N];
  alignas(64) float ctan_[N], caperture_[N], cfocus_[N], ctime_[N];
};

}  // namespace spindle::SPINDLE_KERNEL_NS
