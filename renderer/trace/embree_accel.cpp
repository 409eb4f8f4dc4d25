#include "trace/embree_accel.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <limits>
#include <mutex>
#include <set>

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include "spindle/error.h"
#include "spindle/support/process_limits.h"
#include "spindle/trace/renderer.h"
#include "trace/ray_capture.h"

namespace spindle {

namespace {
/// Embree reports errors through a callback; they are thrown after the call returns.
struct ErrorSink {
  std::mutex mutex;
  std::string error;
  bool outOfMemory = false;
};

void onEmbreeError(void* user, RTCError code, const char* message) {
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard lock(sink->mutex);
  sink->error = "error " + std::to_string(static_cast<int>(code)) + (message ? std::string(": ") + message : "");
  sink->outOfMemory = sink->outOfMemory || code == RTC_ERROR_OUT_OF_MEMORY;
}
}  // namespace

struct EmbreeAccel::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> meshes;
  std::vector<RTCGeometry> instances;
  std::vector<int> instanceMesh;
  std::vector<RTCGeometry> moving;  // ids instances.size() + k; reused from frame to frame
  GroundPlane ground;  // resolved here beside Embree's query (setGround); none: no pass
  // Embree 3.13.5's rtcOccluded16 does not leave out an instance whose time range
  // excludes a lane's time (rtcIntersect16 does): with such instances in the frame,
  // shadow rays are traced as closest-hit rays (tests/motion_test.cpp).
  bool occlusionByIntersection = false;
  ErrorSink errors;
  RayLog* capture = nullptr;  // benchmarks only

  void check(const char* what) {
    std::lock_guard lock(errors.mutex);
    if (!errors.error.empty()) {
      const std::string message = std::string("Embree: ") + what + ": " + errors.error;
      const bool memory = errors.outOfMemory;
      errors.error.clear(), errors.outOfMemory = false;
      // Out of memory is this machine's limit, not the scene's fault: exit 75.
      if (memory) throw ResourceError(message + " (out of memory" + memoryLimitsNote() + ")");
      throw RenderError(message);
    }
  }

  // Builds run single-threaded: they happen once per process, and a build whose
  // primitive order depends on scheduling could change which of two equal hits wins.
  void commitDeterministically(RTCScene scene) {
    tbb::task_arena single(1);
    single.execute([&] { rtcCommitScene(scene); });
  }
};

std::string embreeConfigProblem(const std::string& config) {
  // The keys Embree 3.13's device configuration parser reads (kernels/common/state.cpp).
  static const std::set<std::string> keys = {
      "threads", "user_threads", "set_affinity", "affinity", "start_threads", "isa", "max_isa", "max_builder_isa",
      "frequency_level", "enable_selockmemoryprivilege", "hugepages", "float_exceptions", "verbose", "benchmark", "quality",
      "scene_flags", "max_spatial_split_replications", "presplits", "tessellation_cache_size", "cache_size",
      "alloc_main_block_size", "alloc_num_main_slots", "alloc_thread_block_size", "alloc_single_thread_alloc",
      "instancing_open_min", "instancing_block_size", "instancing_open_max_depth", "instancing_open_factor",
      "instancing_open_max", "object_accel_min_leaf_size", "object_accel_max_leaf_size", "object_accel_mb_min_leaf_size",
      "object_accel_mb_max_leaf_size"};
  static const char* const kinds[] = {"tri", "quad", "line", "hair", "object", "subdiv", "grid", ""};
  size_t start = 0;
  while (start < config.size()) {
    size_t comma = config.find(',', start);
    if (comma == std::string::npos) comma = config.size();
    std::string item = config.substr(start, comma - start);
    start = comma + 1;
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) return "'" + item + "' has no '=value'";
    std::string key = item.substr(0, eq);
    key.erase(key.find_last_not_of(' ') + 1);
    bool known = keys.count(key) > 0;
    for (const char* kind : kinds)  // tri_accel, quad_builder_mb, accel, builder, traverser...
      for (const char* what : {"accel", "builder", "traverser", "accel_mb", "builder_mb", "traverser_mb"})
        known |= key == (*kind ? std::string(kind) + "_" : std::string()) + what;
    if (!known) return "Embree has no setting '" + key + "' (it would ignore it); e.g. isa=avx2, threads=4, verbose=1";
  }
  return "";
}

EmbreeAccel::EmbreeAccel(const std::string& deviceConfig) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(deviceConfig.c_str());
  if (!impl_->device) {
    const RTCError code = rtcGetDeviceError(nullptr);  // (reading it clears it)
    if (code == RTC_ERROR_OUT_OF_MEMORY)
      throw ResourceError("Embree: cannot create a device: out of memory" + memoryLimitsNote());
    throw RenderError("Embree: cannot create a device with config '" + deviceConfig + "' (error " +
                      std::to_string(static_cast<int>(code)) + ")");
  }
  rtcSetDeviceErrorFunction(impl_->device, onEmbreeError, &impl_->errors);
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_LOW);  // rebuilt every frame, few instances
  impl_->check("new scene");
}

EmbreeAccel::~EmbreeAccel() {
  for (RTCGeometry g : impl_->instances) rtcReleaseGeometry(g);
  for (RTCGeometry g : impl_->moving) rtcReleaseGeometry(g);
  if (impl_->top) rtcReleaseScene(impl_->top);
  for (RTCScene s : impl_->meshes) rtcReleaseScene(s);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

int EmbreeAccel::addMesh(const TriangleMesh& mesh) {
  RTCScene scene = rtcNewScene(impl_->device);
  // MEDIUM, not HIGH (spatial splits): on the benchmark's meshes it builds in 4 ms instead
  // of 15 (a one-frame farm task pays that every time) and renders as fast, to the byte.
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.positions.size()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
  impl_->check("allocate mesh buffers");
  std::memcpy(v, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
  std::memcpy(idx, mesh.triangles.data(), mesh.triangles.size() * sizeof(glm::uvec3));
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  impl_->commitDeterministically(scene);
  impl_->check("build mesh");
  impl_->meshes.push_back(scene);
  return static_cast<int>(impl_->meshes.size()) - 1;
}

int EmbreeAccel::addInstance(int meshIndex) {
  RTCGeometry inst = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(inst, impl_->meshes.at(static_cast<size_t>(meshIndex)));
  const unsigned id = rtcAttachGeometry(impl_->top, inst);
  impl_->instances.push_back(inst);
  impl_->instanceMesh.push_back(meshIndex);
  impl_->check("add instance");
  return static_cast<int>(id);
}

void EmbreeAccel::setGround(const GroundPlane& ground) { impl_->ground = ground; }

int EmbreeAccel::instanceCount() const { return static_cast<int>(impl_->instances.size()); }

glm::mat4 EmbreeAccel::transformAt(int id, float time) const {
  const size_t base = impl_->instances.size(), i = static_cast<size_t>(id);
  RTCGeometry g = i < base ? impl_->instances.at(i) : impl_->moving.at(i - base);
  glm::mat4 m(1);
  rtcGetGeometryTransform(g, time, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &m[0][0]);
  return m;
}

void EmbreeAccel::setTransforms(const std::vector<glm::mat4>& worldFromObject, const std::vector<bool>& visible,
                                const std::vector<MovingInstance>& moving) {
  const unsigned base = static_cast<unsigned>(impl_->instances.size());
  impl_->occlusionByIntersection = false;

  for (size_t k = 0; k < std::max(moving.size(), impl_->moving.size()); ++k) {
    if (k == impl_->moving.size()) {
      impl_->moving.push_back(rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE));
      rtcAttachGeometryByID(impl_->top, impl_->moving.back(), base + static_cast<unsigned>(k));
      impl_->check("add a moving instance");
    }
    RTCGeometry inst = impl_->moving[k];
    if (k >= moving.size()) {
      rtcDisableGeometry(inst);
      continue;
    }
    const MovingInstance& m = moving[k];
    rtcSetGeometryInstancedScene(inst, impl_->meshes.at(static_cast<size_t>(impl_->instanceMesh.at(static_cast<size_t>(m.object)))));
    rtcSetGeometryTimeStepCount(inst, static_cast<unsigned>(m.steps.size()));
    rtcSetGeometryTimeRange(inst, m.start, m.end);
    impl_->occlusionByIntersection |= m.start > 0 || m.end < 1;
    for (size_t t = 0; t < m.steps.size(); ++t) {
      const MotionStep& s = m.steps[t];
      RTCQuaternionDecomposition qd;
      rtcInitQuaternionDecomposition(&qd);
      rtcQuaternionDecompositionSetQuaternion(&qd, s.rotation.w, s.rotation.x, s.rotation.y, s.rotation.z);
      rtcQuaternionDecompositionSetScale(&qd, s.scale.x, s.scale.y, s.scale.z);
      rtcQuaternionDecompositionSetShift(&qd, s.shift.x, s.shift.y, s.shift.z);
      rtcQuaternionDecompositionSetTranslation(&qd, s.translation.x, s.translation.y, s.translation.z);
      rtcSetGeometryTransformQuaternion(inst, static_cast<unsigned>(t), &qd);
    }
    rtcEnableGeometry(inst);
    rtcCommitGeometry(inst);
  }
  for (size_t i = 0; i < impl_->instances.size(); ++i) {
    RTCGeometry inst = impl_->instances[i];
    if (!visible[i]) {
      rtcDisableGeometry(inst);
      continue;
    }
    rtcEnableGeometry(inst);
    // glm is column-major: the 4x4 column-major layout Embree takes as-is.
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, &worldFromObject[i][0][0]);
    rtcCommitGeometry(inst);
  }

  impl_->commitDeterministically(impl_->top);
  impl_->check("commit frame transforms");
}

// Our packets are Embree's structures field for field: passed in place, never copied.
#define SPINDLE_SAME_FIELD(ours, theirs) static_assert(offsetof(RayHitPacket, ours) == offsetof(RTCRayHit16, theirs))
SPINDLE_SAME_FIELD(ray.ox, ray.org_x);
SPINDLE_SAME_FIELD(ray.tnear, ray.tnear);
SPINDLE_SAME_FIELD(ray.dx, ray.dir_x);
SPINDLE_SAME_FIELD(ray.time, ray.time);
SPINDLE_SAME_FIELD(ray.tfar, ray.tfar);
SPINDLE_SAME_FIELD(ray.mask, ray.mask);
SPINDLE_SAME_FIELD(ray.valid, ray.id);
SPINDLE_SAME_FIELD(ray.flags, ray.flags);
SPINDLE_SAME_FIELD(hit.ngx, hit.Ng_x);
SPINDLE_SAME_FIELD(hit.u, hit.u);
SPINDLE_SAME_FIELD(hit.prim, hit.primID);
SPINDLE_SAME_FIELD(hit.geom, hit.geomID);
SPINDLE_SAME_FIELD(hit.instance, hit.instID);
#undef SPINDLE_SAME_FIELD
static_assert(sizeof(RayHitPacket) == sizeof(RTCRayHit16) && sizeof(RayPacket) == sizeof(RTCRay16));

void EmbreeAccel::setCapture(RayLog* log) { impl_->capture = log; }

SPINDLE_HOT void EmbreeAccel::intersect(RayHitPacket& packet, bool coherent) const {
  if (impl_->capture) impl_->capture->keep(coherent ? RayLog::kCamera : RayLog::kSecondary, packet.ray);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  if (coherent) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RayPacket& r = packet.ray;
  HitPacket& hit = packet.hit;
  for (int i = 0; i < kPacketSize; ++i) {
    hit.geom[i] = hit.instance[i] = RTC_INVALID_GEOMETRY_ID;
    // Embree leaves a miss's normal unwritten; lane loops read it (then discard it).
    hit.ngx[i] = hit.ngy[i] = hit.ngz[i] = 0;
  }
  rtcIntersect16(r.valid, impl_->top, &context, reinterpret_cast<RTCRayHit16*>(&packet));
  if (impl_->ground.nearestHits) impl_->ground.nearestHits(impl_->ground.height, packet);
}

SPINDLE_HOT void EmbreeAccel::occluded(RayPacket& rays, std::int32_t occluded[kPacketSize]) const {
  if (impl_->capture) impl_->capture->keep(RayLog::kShadow, rays);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);  // incoherent: the coherent flag hangs rtcOccluded16 here
  // Embree marks an occluded ray by setting its tfar to -inf.
  constexpr float kBlocked = -std::numeric_limits<float>::infinity();
  if (impl_->occlusionByIntersection) {
    RayHitPacket packet;
    packet.ray = rays;
    for (int i = 0; i < kPacketSize; ++i) packet.hit.geom[i] = packet.hit.instance[i] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect16(rays.valid, impl_->top, &context, reinterpret_cast<RTCRayHit16*>(&packet));
    for (int i = 0; i < kPacketSize; ++i) rays.tfar[i] = packet.hit.instance[i] != RTC_INVALID_GEOMETRY_ID ? kBlocked : rays.tfar[i];
  } else {
    rtcOccluded16(rays.valid, impl_->top, &context, reinterpret_cast<RTCRay16*>(&rays));
  }
  if (impl_->ground.blockedRays) return impl_->ground.blockedRays(impl_->ground.height, rays, occluded);  // reads the mark too
  // (& rather than &&: a loop without branches, which vectorises.)
  for (int i = 0; i < kPacketSize; ++i) occluded[i] = (rays.valid[i] != 0) & (rays.tfar[i] == kBlocked);
}

}  // namespace spindle
