// The frame loop: evaluate the animation, set the instance transforms, then trace 4x4
// pixel blocks of 16-wide packets in parallel tiles. Every pixel is a pure function of
// (scene, frame, pixel): tiles share nothing but the read-only frame data.
#include "spindle/renderer.h"

#include <sched.h>

#include <chrono>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "embree_accel.h"
#include "shading.h"
#include "spindle/animation.h"
#include "spindle/mesh.h"
#include "spindle/sampling.h"

namespace spindle {

int availableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return 1;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kBlock = 4;  // a packet covers kBlock x kBlock pixels

/// Per object, per frame: what shading needs, computed once per frame.
struct FrameInstance {
  glm::mat3 normalFromObject;  // inverse transpose of the linear part
  const TriangleMesh* mesh;
  int material;
  float id;
};

struct FrameData {
  int frame;
  CameraState camera;
  glm::vec3 camPos, camForward, camRight, camUp;
  float tanHalfFov, aspect;
  std::vector<FrameInstance> instances;
};

struct SurfaceHit {
  glm::vec3 p, ns, ng;  // shading and geometric normals, both facing the incoming ray
  const Material* material;
  float id;
};

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

struct Renderer::Impl {
  SceneDesc scene;
  RenderOptions options;
  std::unique_ptr<EmbreeAccel> accel;
  std::vector<TriangleMesh> meshes;     // per shape (empty when unused)
  std::vector<int> objectMesh;          // object → index into meshes
  std::vector<Material> materials;      // scene materials, then the default
  std::vector<Light> lights;
  Background background;
  glm::vec3 ambient{0};
  tbb::task_arena arena;
  double buildSeconds = 0;

  FrameData prepare(int frame);
  void renderTile(const FrameData& fd, int x0, int y0, int x1, int y1, Framebuffer& fb, FrameStats& stats) const;
  void shadeBlock(const FrameData& fd, int bx, int by, Framebuffer& fb, FrameStats& stats) const;
  bool hitGround(const RayPacket& rays, int i, float tMax, float& t) const;
  bool groundBlocks(const glm::vec3& p, const glm::vec3& wi, float distance) const;
  void trace(const FrameData& fd, RayPacket& rays, glm::vec3 weight[kPacketSize], int depth, std::uint64_t sampleKey[kPacketSize], glm::vec3 radiance[kPacketSize], SurfaceHit* firstHits, bool* firstHit,
             float* firstT, FrameStats& stats) const;
};

Renderer::Renderer(const SceneDesc& scene, const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = scene;
  m.options = options;
  const int threads = options.threads > 0 ? options.threads : availableCpus();
  m.arena.initialize(threads);
  const auto start = std::chrono::steady_clock::now();
  m.accel = std::make_unique<EmbreeAccel>(options.embreeConfig);

  // Build each shape that an object uses, once.
  m.meshes.resize(scene.shapes.size());
  std::vector<int> accelMesh(scene.shapes.size(), -1);
  for (const ObjectDesc& o : scene.objects) {
    const size_t s = static_cast<size_t>(o.shape);
    if (accelMesh[s] < 0) {
      m.meshes[s] = buildRevolvedMesh(scene.shapes[s]);
      accelMesh[s] = m.accel->addMesh(m.meshes[s]);
    }
    m.objectMesh.push_back(o.shape);
    m.accel->addInstance(accelMesh[s]);
  }
  for (const MaterialDesc& d : scene.materials) m.materials.push_back(makeMaterial(d));
  m.materials.push_back(makeMaterial(MaterialDesc{}));  // for objects that name none
  for (const LightDesc& l : scene.lights) m.lights.push_back(makeLight(l));
  m.background = {glm::vec3(scene.background.top), glm::vec3(scene.background.bottom)};
  m.ambient = glm::vec3(scene.ambient);
  m.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Renderer::~Renderer() = default;

double Renderer::buildSeconds() const { return impl_->buildSeconds; }
int Renderer::threads() const { return impl_->arena.max_concurrency(); }

FrameData Renderer::Impl::prepare(int frame) {
  const FrameState state = evaluate(scene, frame);
  FrameData fd;
  fd.frame = frame;
  fd.camera = state.camera;
  fd.camPos = glm::vec3(state.camera.position);
  fd.camForward = glm::vec3(state.camera.forward);
  fd.camRight = glm::vec3(state.camera.right);
  fd.camUp = glm::vec3(state.camera.up);
  fd.tanHalfFov = static_cast<float>(std::tan(state.camera.fovDegrees * 3.14159265358979323846 / 360));
  fd.aspect = static_cast<float>(scene.render.width) / static_cast<float>(scene.render.height);
  // Debian's Embree aborts the process on NaN/inf ray data: refuse a bad camera here.
  if (!finite(fd.camPos) || !finite(fd.camForward) || !finite(fd.camRight) || !finite(fd.camUp))
    throw RenderError("frame " + std::to_string(frame) + ": the camera is not finite (check its keys)");
  std::vector<glm::mat4> transforms;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const glm::dmat4& w = state.objects[i].worldFromObject;
    transforms.emplace_back(w);
    FrameInstance inst;
    inst.normalFromObject = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(w))));
    inst.mesh = &meshes[static_cast<size_t>(objectMesh[i])];
    inst.material = scene.objects[i].material >= 0 ? scene.objects[i].material : static_cast<int>(materials.size()) - 1;
    inst.id = static_cast<float>(i + 1);
    fd.instances.push_back(inst);
    for (int c = 0; c < 4; ++c)
      if (!finite(glm::vec3(transforms.back()[c])))
        throw RenderError("frame " + std::to_string(frame) + ": object '" + scene.objects[i].name + "' has a non-finite transform");
  }
  accel->setTransforms(transforms);
  return fd;
}

bool Renderer::Impl::hitGround(const RayPacket& rays, int i, float tMax, float& t) const {
  if (!scene.ground.enabled || rays.dz[i] == 0) return false;
  const float tg = (static_cast<float>(scene.ground.height) - rays.oz[i]) / rays.dz[i];
  if (!(tg > rays.tnear[i] && tg < tMax)) return false;
  t = tg;
  return true;
}

bool Renderer::Impl::groundBlocks(const glm::vec3& p, const glm::vec3& wi, float distance) const {
  if (!scene.ground.enabled || wi.z == 0) return false;
  const float tg = (static_cast<float>(scene.ground.height) - p.z) / wi.z;
  return tg > 0 && tg < distance;
}

void Renderer::Impl::trace(const FrameData& fd, RayPacket& rays, glm::vec3 weight[kPacketSize], int depth,
                           std::uint64_t sampleKey[kPacketSize],
                           glm::vec3 radiance[kPacketSize], SurfaceHit* firstHits, bool* firstHit, float* firstT,
                           FrameStats& stats) const {
  HitPacket hits;
  accel->intersect(rays, hits, depth == 0);

  SurfaceHit surf[kPacketSize];
  bool has[kPacketSize] = {};
  for (int i = 0; i < kPacketSize; ++i) {
    if (!rays.valid[i]) continue;
    (depth == 0 ? stats.cameraRays : stats.secondaryRays)++;
    const glm::vec3 o(rays.ox[i], rays.oy[i], rays.oz[i]);
    const glm::vec3 d(rays.dx[i], rays.dy[i], rays.dz[i]);
    const bool objectHit = hits.instance[i] != kNoHit;
    float t = objectHit ? hits.t[i] : rays.tfar[i];
    float tg;
    SurfaceHit& s = surf[i];
    if (hitGround(rays, i, t, tg)) {
      t = tg;
      s.p = o + t * d;
      s.ng = s.ns = glm::vec3(0, 0, d.z < 0 ? 1.0f : -1.0f);
      const auto& g = scene.ground;
      int mat = g.material;
      if (g.checkerMaterial >= 0) {
        const double size = g.checkerSize;
        const long cx = static_cast<long>(std::floor(s.p.x / size)), cy = static_cast<long>(std::floor(s.p.y / size));
        if ((cx + cy) & 1) mat = g.checkerMaterial;
      }
      s.material = &materials[static_cast<size_t>(mat)];
      s.id = 0;
    } else if (objectHit) {
      const FrameInstance& inst = fd.instances[hits.instance[i]];
      const TriangleMesh& mesh = *inst.mesh;
      const unsigned prim = hits.prim[i];
      const glm::uvec3 ni = mesh.normalIndices[prim];
      const float u = hits.u[i], v = hits.v[i];
      const glm::vec3 nObj = (1 - u - v) * mesh.normals[ni.x] + u * mesh.normals[ni.y] + v * mesh.normals[ni.z];
      s.p = o + t * d;
      s.ng = glm::normalize(inst.normalFromObject * glm::vec3(hits.ngx[i], hits.ngy[i], hits.ngz[i]));
      s.ns = glm::normalize(inst.normalFromObject * nObj);
      // Face the viewer: geometric normal first, then keep the shading normal on its side.
      if (glm::dot(s.ng, d) > 0) s.ng = -s.ng;
      if (glm::dot(s.ns, s.ng) < 0) s.ns = -s.ns;
      s.material = &materials[static_cast<size_t>(inst.material)];
      s.id = inst.id;
    } else {
      radiance[i] += weight[i] * background.radiance(d);
      continue;
    }
    if (!finite(s.p) || !finite(s.ns)) continue;  // a degenerate hit: treat as dark
    has[i] = true;
    if (depth == 0) {
      firstHits[i] = s;
      firstHit[i] = true;
      firstT[i] = t;
    }
  }

  // Direct light: one shadow packet per light sample, the lanes that face the light.
  glm::vec3 local[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i)
    local[i] = has[i] ? ambient * surf[i].material->albedo : glm::vec3(0);
  for (size_t li = 0; li < lights.size(); ++li) {
    const Light& light = lights[li];
    for (int k = 0; k < light.samples; ++k) {
      RayPacket shadow;
      glm::vec3 contrib[kPacketSize];
      bool any = false;
      for (int i = 0; i < kPacketSize; ++i) {
        shadow.setInactive(i);
        if (!has[i]) continue;
        const SurfaceHit& s = surf[i];
        const std::uint64_t h = hashCoords(sampleKey[i], static_cast<std::uint64_t>(depth), li, static_cast<std::uint64_t>(k));
        const LightSample ls = sampleLight(light, s.p, hashToFloat(h), hashToFloat(mix64(h)));
        const float cosS = glm::dot(s.ns, ls.wi);
        if (cosS <= 0 || glm::dot(s.ng, ls.wi) <= 0 || ls.irradiance == glm::vec3(0)) continue;
        const glm::vec3 wo(-rays.dx[i], -rays.dy[i], -rays.dz[i]);
        contrib[i] = evalBrdf(*s.material, s.ns, wo, ls.wi) * ls.irradiance * (cosS / static_cast<float>(light.samples));
        const float scale = std::max({1.0f, std::abs(s.p.x), std::abs(s.p.y), std::abs(s.p.z)});
        const glm::vec3 origin = s.p + s.ng * (1e-4f * scale);
        const float tfar = std::isfinite(ls.distance) ? ls.distance * (1 - 1e-4f) : 1e30f;
        if (groundBlocks(origin, ls.wi, tfar)) continue;
        if (!finite(origin) || !finite(ls.wi) || !(tfar > 0)) continue;
        shadow.valid[i] = -1;
        shadow.ox[i] = origin.x, shadow.oy[i] = origin.y, shadow.oz[i] = origin.z;
        shadow.dx[i] = ls.wi.x, shadow.dy[i] = ls.wi.y, shadow.dz[i] = ls.wi.z;
        shadow.tnear[i] = 0;
        shadow.tfar[i] = tfar;
        any = true;
      }
      if (!any) continue;
      bool blocked[kPacketSize];
      accel->occluded(shadow, blocked);
      for (int i = 0; i < kPacketSize; ++i)
        if (shadow.valid[i]) {
          stats.shadowRays++;
          if (!blocked[i]) local[i] += contrib[i];
        }
    }
  }

  // Mirror reflection: the lanes with a reflective surface continue as one packet.
  RayPacket next;
  glm::vec3 nextWeight[kPacketSize];
  bool anyNext = false;
  for (int i = 0; i < kPacketSize; ++i) {
    next.setInactive(i);
    if (!has[i]) continue;
    const float refl = surf[i].material->reflectivity;
    radiance[i] += weight[i] * (1 - refl) * local[i];
    if (refl <= 0 || depth >= scene.render.maxDepth) continue;
    const glm::vec3 d(rays.dx[i], rays.dy[i], rays.dz[i]);
    const glm::vec3 r = glm::normalize(d - 2 * glm::dot(d, surf[i].ns) * surf[i].ns);
    if (glm::dot(r, surf[i].ng) <= 0) continue;  // would go into the surface
    const float scale = std::max({1.0f, std::abs(surf[i].p.x), std::abs(surf[i].p.y), std::abs(surf[i].p.z)});
    const glm::vec3 origin = surf[i].p + surf[i].ng * (1e-4f * scale);
    if (!finite(origin) || !finite(r)) continue;
    next.valid[i] = -1;
    next.ox[i] = origin.x, next.oy[i] = origin.y, next.oz[i] = origin.z;
    next.dx[i] = r.x, next.dy[i] = r.y, next.dz[i] = r.z;
    next.tnear[i] = 0;
    next.tfar[i] = kInf;
    nextWeight[i] = weight[i] * refl;
    anyNext = true;
  }
  if (anyNext)
    trace(fd, next, nextWeight, depth + 1, sampleKey, radiance, firstHits, firstHit, firstT, stats);
}

void Renderer::Impl::shadeBlock(const FrameData& fd, int bx, int by, Framebuffer& fb, FrameStats& stats) const {
  const RenderSettings& rs = scene.render;
  const int W = rs.width, H = rs.height, S = rs.samples;
  glm::vec3 sum[kPacketSize] = {};
  glm::vec3 normalSum[kPacketSize] = {}, albedoSum[kPacketSize] = {};
  float coverage[kPacketSize] = {};
  float nearest[kPacketSize], nearestId[kPacketSize] = {};
  int pixel[kPacketSize];
  std::uint32_t pattern[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i) {
    nearest[i] = kInf;
    const int px = bx + i % kBlock, py = by + i / kBlock;
    pixel[i] = (px < W && py < H) ? py * W + px : -1;
    pattern[i] = static_cast<std::uint32_t>(hashCoords(rs.seed, static_cast<std::uint64_t>(fd.frame), static_cast<std::uint64_t>(pixel[i])));
  }
  for (int s = 0; s < S; ++s) {
    RayPacket cam;
    glm::vec3 weight[kPacketSize], radiance[kPacketSize];
    std::uint64_t key[kPacketSize];
    SurfaceHit first[kPacketSize];
    bool firstHit[kPacketSize] = {};
    float firstT[kPacketSize];
    for (int i = 0; i < kPacketSize; ++i) {
      weight[i] = glm::vec3(1);
      radiance[i] = glm::vec3(0);
      if (pixel[i] < 0) {
        cam.setInactive(i);
        continue;
      }
      key[i] = hashCoords(rs.seed, static_cast<std::uint64_t>(fd.frame), static_cast<std::uint64_t>(pixel[i]), static_cast<std::uint64_t>(s));
      const glm::vec2 jitter = glm::min(correlatedMultiJitter(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(S), pattern[i]),
                                        glm::vec2(0.99999994f));
      const float px = static_cast<float>(pixel[i] % W) + jitter.x, py = static_cast<float>(pixel[i] / W) + jitter.y;
      const float x = (2 * px / static_cast<float>(W) - 1) * fd.tanHalfFov * fd.aspect;
      const float y = (1 - 2 * py / static_cast<float>(H)) * fd.tanHalfFov;
      const glm::vec3 d = glm::normalize(fd.camForward + x * fd.camRight + y * fd.camUp);
      cam.valid[i] = -1;
      cam.ox[i] = fd.camPos.x, cam.oy[i] = fd.camPos.y, cam.oz[i] = fd.camPos.z;
      cam.dx[i] = d.x, cam.dy[i] = d.y, cam.dz[i] = d.z;
      cam.tnear[i] = 0;
      cam.tfar[i] = kInf;
    }
    trace(fd, cam, weight, 0, key, radiance, first, firstHit, firstT, stats);
    for (int i = 0; i < kPacketSize; ++i) {
      if (pixel[i] < 0) continue;
      sum[i] += radiance[i];
      if (!firstHit[i]) continue;
      coverage[i] += 1;
      normalSum[i] += first[i].ns;
      albedoSum[i] += first[i].material->albedo;
      const float z = firstT[i] * glm::dot(glm::vec3(cam.dx[i], cam.dy[i], cam.dz[i]), fd.camForward);
      if (z < nearest[i]) nearest[i] = z, nearestId[i] = first[i].id;
    }
  }
  const float inv = 1.0f / static_cast<float>(S);
  for (int i = 0; i < kPacketSize; ++i) {
    if (pixel[i] < 0) continue;
    const size_t p = static_cast<size_t>(pixel[i]);
    fb.rgba[4 * p + 0] = sum[i].x * inv;
    fb.rgba[4 * p + 1] = sum[i].y * inv;
    fb.rgba[4 * p + 2] = sum[i].z * inv;
    fb.rgba[4 * p + 3] = coverage[i] * inv;
    if (!fb.depth.empty()) fb.depth[p] = nearest[i];
    if (!fb.normal.empty())
      for (int c = 0; c < 3; ++c) fb.normal[3 * p + c] = normalSum[i][c] * inv;
    if (!fb.albedo.empty())
      for (int c = 0; c < 3; ++c) fb.albedo[3 * p + c] = albedoSum[i][c] * inv;
    if (!fb.id.empty()) fb.id[p] = nearestId[i];
  }
}

void Renderer::Impl::renderTile(const FrameData& fd, int x0, int y0, int x1, int y1, Framebuffer& fb, FrameStats& stats) const {
  for (int by = y0; by < y1; by += kBlock)
    for (int bx = x0; bx < x1; bx += kBlock) shadeBlock(fd, bx, by, fb, stats);
}

Framebuffer Renderer::render(int frame, FrameStats* stats, const std::atomic<bool>* cancel) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  const RenderSettings& rs = m.scene.render;
  Framebuffer fb;
  fb.width = rs.width;
  fb.height = rs.height;
  const size_t n = fb.pixelCount();
  fb.rgba.assign(4 * n, 0.0f);
  if (rs.passDepth) fb.depth.assign(n, 0.0f);
  if (rs.passNormal) fb.normal.assign(3 * n, 0.0f);
  if (rs.passAlbedo) fb.albedo.assign(3 * n, 0.0f);
  if (rs.passId) fb.id.assign(n, 0.0f);

  const FrameData fd = m.prepare(frame);
  const int tile = std::max(kBlock, (m.options.tileSize / kBlock) * kBlock);
  const int tilesX = (rs.width + tile - 1) / tile, tilesY = (rs.height + tile - 1) / tile;
  std::atomic<std::uint64_t> cameraRays{0}, shadowRays{0}, secondaryRays{0};
  std::atomic<bool> cancelled{false};
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t < r.end(); ++t) {
        if (cancel && cancel->load(std::memory_order_relaxed)) {
          cancelled = true;
          return;
        }
        const int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
        FrameStats local;
        m.renderTile(fd, x0, y0, std::min(x0 + tile, rs.width), std::min(y0 + tile, rs.height), fb, local);
        cameraRays += local.cameraRays;
        shadowRays += local.shadowRays;
        secondaryRays += local.secondaryRays;
      }
    });
  });
  if (cancelled) throw RenderCancelled{};
  if (stats) {
    stats->cameraRays = cameraRays;
    stats->shadowRays = shadowRays;
    stats->secondaryRays = secondaryRays;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return fb;
}

}  // namespace spindle
