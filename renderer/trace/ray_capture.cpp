#include "trace/ray_capture.h"

namespace spindle {

namespace {
thread_local PacketLog* tLog = nullptr;
}

void PacketLog::keep(Kind kind, const RayPacket& packet) {
  (kind == kCamera ? camera : kind == kShadow ? shadow : secondary).push_back(packet);
}

PacketLog* packetLogOfThisThread() { return tLog; }

ScopedPacketLog::ScopedPacketLog(PacketLog* log) : previous_(tLog) { tLog = log; }
ScopedPacketLog::~ScopedPacketLog() { tLog = previous_; }

}  // namespace spindle
