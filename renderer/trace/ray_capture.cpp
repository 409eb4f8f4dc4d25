#include "trace/ray_capture.h"

namespace spindle {

void RayLog::keep(Kind kind, const RayPacket& packet) {
  std::lock_guard lock(mutex);
  (kind == kCamera ? camera : kind == kShadow ? shadow : secondary).push_back(packet);
}

}  // namespace spindle
