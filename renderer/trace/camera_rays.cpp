#include "trace/camera_rays.h"

#include <algorithm>
#include <type_traits>

#include "trace/sampling.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

SPINDLE_HOT PixelBlock::PixelBlock(const TracerScene& s, const FrameData& f, int blockX, int blockY) : bx(blockX), by(blockY) {
  for (int i = 0; i < N; ++i) {
    const int x = bx + i % kBlock, y = by + i / kBlock;
    pixel[i] = (x < s.width && y < s.height) ? y * s.width + x : -1;
    key[i] = hashCoords(s.seed, static_cast<std::uint64_t>(f.frame), static_cast<std::uint64_t>(pixel[i]));
    anyOutside |= pixel[i] < 0;
  }
}

SPINDLE_HOT CameraRays::CameraRays(const TracerScene& s, const FrameData& f, const PixelBlock& pixels)
    : s_(s), f_(f), pixels_(pixels),
      frameCamera_{f.camPos, f.camForward, f.camRight, f.camUp, f.tanHalfFov, f.aperture, f.focusDistance} {
  for (int i = 0; i < N; ++i) {
    baseX_[i] = static_cast<float>(pixels.bx + i % kBlock);
    baseY_[i] = static_cast<float>(pixels.by + i / kBlock);
    // A per-pixel toroidal shift of the shared stratified pattern.
    shiftX_[i] = hashToFloat(pixels.key[i]);
    shiftY_[i] = hashToFloat(mix64(pixels.key[i]));
  }
  lens_ = f.aperture > 0;
  for (const CameraStep& c : f.cameraSteps) lens_ |= c.aperture > 0;
  cameraMoves_ = f.cameraSteps.size() > 1;
  // The lanes are read by the lens and by a moving camera only (then set per sample).
  if (lens_ && !cameraMoves_)
    for (int i = 0; i < N; ++i) setLaneCamera(i, frameCamera_);
  for (int i = 0; i < N; ++i) ctime_[i] = 0;
  // Shutter times: one stratified pattern, under a per-pixel shift and rotation of the
  // sample index (so that time is not tied to the pixel pattern's order).
  if (f.shutterOpen)
    for (int i = 0; i < N; ++i) {
      const std::uint64_t timeKey = mix64(pixels.key[i] ^ 0x74696d65ull);  // "time"
      timeShift_[i] = hashToFloat(timeKey);
      timeRotation_[i] = timeKey >> 32;
    }
}

void CameraRays::setLaneCamera(int i, const CameraStep& c) {
  cpx_[i] = c.position.x, cpy_[i] = c.position.y, cpz_[i] = c.position.z;
  cfx_[i] = c.forward.x, cfy_[i] = c.forward.y, cfz_[i] = c.forward.z;
  crx_[i] = c.right.x, cry_[i] = c.right.y, crz_[i] = c.right.z;
  cux_[i] = c.up.x, cuy_[i] = c.up.y, cuz_[i] = c.up.z;
  ctan_[i] = c.tanHalfFov, caperture_[i] = c.aperture, cfocus_[i] = c.focusDistance;
}

SPINDLE_HOT void CameraRays::generate(int sample, RayPacket& __restrict cam) {
  if (f_.shutterOpen) {
    shutterTimes(sample);
    if (cameraMoves_) cameraAtLaneTimes();
  }
  if (cameraMoves_) pinholeRays<true>(sample, cam);
  else pinholeRays<false>(sample, cam);
  if (lens_) thinLens(sample, cam);
}

void CameraRays::shutterTimes(int sample) {
  const auto S = static_cast<std::uint64_t>(s_.samples);
  for (int i = 0; i < N; ++i) {
    float t = s_.timePattern[static_cast<size_t>((static_cast<std::uint64_t>(sample) + timeRotation_[i]) % S)] + timeShift_[i];
    t -= static_cast<float>(static_cast<int>(t));
    ctime_[i] = t;
  }
}

void CameraRays::cameraAtLaneTimes() {
  const int n = static_cast<int>(f_.cameraSteps.size()) - 1;
  for (int i = 0; i < N; ++i) {
    const float x = ctime_[i] * static_cast<float>(n);
    const int k = std::min(static_cast<int>(x), n - 1);
    const float u = x - static_cast<float>(k);
    const CameraStep &a = f_.cameraSteps[static_cast<size_t>(k)], &b = f_.cameraSteps[static_cast<size_t>(k + 1)];
    auto lerp = [u](float p, float q) { return p + (q - p) * u; };
    cpx_[i] = lerp(a.position.x, b.position.x), cpy_[i] = lerp(a.position.y, b.position.y), cpz_[i] = lerp(a.position.z, b.position.z);
    cfx_[i] = lerp(a.forward.x, b.forward.x), cfy_[i] = lerp(a.forward.y, b.forward.y), cfz_[i] = lerp(a.forward.z, b.forward.z);
    crx_[i] = lerp(a.right.x, b.right.x), cry_[i] = lerp(a.right.y, b.right.y), crz_[i] = lerp(a.right.z, b.right.z);
    cux_[i] = lerp(a.up.x, b.up.x), cuy_[i] = lerp(a.up.y, b.up.y), cuz_[i] = lerp(a.up.z, b.up.z);
    ctan_[i] = lerp(a.tanHalfFov, b.tanHalfFov), caperture_[i] = lerp(a.aperture, b.aperture), cfocus_[i] = lerp(a.focusDistance, b.focusDistance);
  }
}

/// Straight-line lane arithmetic, so that the compiler vectorises it; a camera that holds
/// still is read as loop constants (the same values: the same bits).
template <bool kLanes>
void CameraRays::pinholeRays(int sample, RayPacket& __restrict cam) const {
  const glm::vec2 base = s_.samplePattern[static_cast<size_t>(sample)];
  const CameraStep& c = frameCamera_;
  const float W = static_cast<float>(s_.width), H = static_cast<float>(s_.height);
  for (int i = 0; i < N; ++i) {
    const float tanHalf = kLanes ? ctan_[i] : c.tanHalfFov;
    const float fx = kLanes ? cfx_[i] : c.forward.x, fy = kLanes ? cfy_[i] : c.forward.y, fz = kLanes ? cfz_[i] : c.forward.z;
    const float rx = kLanes ? crx_[i] : c.right.x, ry = kLanes ? cry_[i] : c.right.y, rz = kLanes ? crz_[i] : c.right.z;
    const float ux = kLanes ? cux_[i] : c.up.x, uy = kLanes ? cuy_[i] : c.up.y, uz = kLanes ? cuz_[i] : c.up.z;
    float jx = base.x + shiftX_[i], jy = base.y + shiftY_[i];
    jx -= static_cast<float>(static_cast<int>(jx));  // jx in [0, 2): wrap to [0, 1)
    jy -= static_cast<float>(static_cast<int>(jy));
    const float sx = 2 * tanHalf * f_.aspect / W, sy = 2 * tanHalf / H;
    const float ox = tanHalf * f_.aspect, oy = tanHalf;
    const float x = (baseX_[i] + jx) * sx - ox;
    const float y = oy - (baseY_[i] + jy) * sy;
    const float dx = fx + x * rx + y * ux;
    const float dy = fy + x * ry + y * uy;
    const float dz = fz + x * rz + y * uz;
    const float inv = 1.0f / std::sqrt(dx * dx + dy * dy + dz * dz);
    cam.valid[i] = -1;
    cam.ox[i] = kLanes ? cpx_[i] : c.position.x;
    cam.oy[i] = kLanes ? cpy_[i] : c.position.y;
    cam.oz[i] = kLanes ? cpz_[i] : c.position.z;
    cam.dx[i] = dx * inv;
    cam.dy[i] = dy * inv;
    cam.dz[i] = dz * inv;
    cam.tnear[i] = 0;
    cam.tfar[i] = kInf;
    cam.time[i] = ctime_[i];
  }
}

/// A thin lens: each sample leaves a point of the lens (stratified by the same pattern,
/// under its own per-pixel shift and rotation of the sample index) towards the point where
/// its pinhole ray meets the plane in focus. A pinhole camera never runs this, so its
/// frames keep their bytes.
void CameraRays::thinLens(int sample, RayPacket& __restrict cam) const {
  const auto S = static_cast<std::uint64_t>(s_.samples);
  for (int i = 0; i < N; ++i) {
    const float R = caperture_[i], focus = cfocus_[i];
    const float px = cpx_[i], py = cpy_[i], pz = cpz_[i];
    const float fx = cfx_[i], fy = cfy_[i], fz = cfz_[i];
    const float rx = crx_[i], ry = cry_[i], rz = crz_[i], ux = cux_[i], uy = cuy_[i], uz = cuz_[i];
    const std::uint64_t lensKey = mix64(pixels_.key[i] ^ 0x6c656e73ull);  // "lens"
    const glm::vec2 lb = s_.samplePattern[static_cast<size_t>((static_cast<std::uint64_t>(sample) + (lensKey >> 32)) % S)];
    float lu = lb.x + hashToFloat(lensKey), lv = lb.y + hashToFloat(mix64(lensKey));
    lu -= static_cast<float>(static_cast<int>(lu));
    lv -= static_cast<float>(static_cast<int>(lv));
    // Shirley and Chiu's concentric map of the square onto the unit disc.
    const float a = 2 * lu - 1, b = 2 * lv - 1;
    float lx = 0, ly = 0;
    if (a != 0 || b != 0) {
      const bool wide = std::abs(a) > std::abs(b);
      const float r = wide ? a : b, phi = wide ? 0.785398163f * (b / a) : 1.570796327f - 0.785398163f * (a / b);
      lx = r * std::cos(phi), ly = r * std::sin(phi);
    }
    const float ox0 = px + R * (lx * rx + ly * ux), oy0 = py + R * (lx * ry + ly * uy), oz0 = pz + R * (lx * rz + ly * uz);
    // The pinhole ray meets the focus plane at distance `focus` along forward.
    const float along = focus / (cam.dx[i] * fx + cam.dy[i] * fy + cam.dz[i] * fz);
    const float tx = px + cam.dx[i] * along - ox0, ty = py + cam.dy[i] * along - oy0, tz = pz + cam.dz[i] * along - oz0;
    const float inv = 1.0f / std::sqrt(tx * tx + ty * ty + tz * tz);
    cam.ox[i] = ox0, cam.oy[i] = oy0, cam.oz[i] = oz0;
    cam.dx[i] = tx * inv, cam.dy[i] = ty * inv, cam.dz[i] = tz * inv;
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
