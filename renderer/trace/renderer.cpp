// The frame loop: evaluate the animation, set the instance transforms, then trace 4x4
// pixel blocks of 16-wide packets in parallel tiles (the kernels: kernels.h). Every pixel is a
// pure function of (scene, frame, pixel): tiles share nothing but read-only frame data.
#include "spindle/trace/renderer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <new>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "trace/embree_accel.h"
#include "trace/kernels.h"
#include "trace/ray_capture.h"
#include "trace/lights.h"
#include "trace/bsdf.h"
#include "trace/environment.h"
#include "trace/material_maps.h"
#include "trace/shading_isa.h"
#include "image/image_module.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/image/image_size.h"
#include "spindle/animation/animation.h"
#include "spindle/animation/camera_projection.h"
#include "spindle/animation/motion.h"
#include "spindle/error.h"
#include "spindle/geometry/mesh.h"
#include "spindle/scene/profile.h"
#include "spindle/support/constants.h"
#include "spindle/support/process_limits.h"
#include "trace/sampling.h"

namespace spindle {

void checkRenderOptions(const RenderOptions& o) {
  if (o.tileSize < 4 || o.tileSize > 1024 || o.tileSize % kBlock != 0)
    throw UsageError("--tile-size must be a multiple of 4 in [4, 1024] (got " + std::to_string(o.tileSize) + ")");
  if (const std::string problem = embreeConfigProblem(o.embreeConfig); !problem.empty())
    throw UsageError("--embree-config '" + o.embreeConfig + "': " + problem);
  std::string known = "auto";
  bool found = o.shadingIsa == "auto";
  for (const std::string& s : supportedShadingIsas()) {
    found |= o.shadingIsa == s;
    known += ", " + s;
  }
  if (!found) {
    const bool aName = o.shadingIsa == "baseline" || o.shadingIsa == "avx2" || o.shadingIsa == "avx512";
    throw UsageError("--shading-isa: '" + o.shadingIsa + "' " +
                     (aName ? "is not available on this CPU or in this build" : "is not a kernel build (auto, baseline, avx2, avx512)") +
                     " (available here: " + known + ")");
  }
}

std::uint64_t framebufferBytes(const RenderSettings& rs) {
  int floatsPerPixel = 4;
  for (const PassInfo& info : kPasses) floatsPerPixel += rs.passes.has(info.pass) ? info.components : 0;
  floatsPerPixel += 2 * rs.cryptomatte.levels * (int{rs.cryptomatte.object} + int{rs.cryptomatte.material});
  return static_cast<std::uint64_t>(rs.width) * static_cast<std::uint64_t>(rs.height) * static_cast<std::uint64_t>(floatsPerPixel) *
         sizeof(float);
}

MemoryEstimate estimateMemory(const SceneDesc& scene, const std::vector<int>& frames) {
  // The process before any frame (libraries, the scene): 16 MiB resident measured, and
  // Embree's device with its threads' stacks about 130 MiB of address space. A frame's
  // encoder takes up to half its buffers again; two frames overlap when they fit.
  constexpr std::uint64_t kMiB = 1 << 20, kProcessResident = 24 * kMiB, kDeviceAddressSpace = 130 * kMiB;
  MemoryEstimate e;
  e.buffers = framebufferBytes(scene.render);
  std::vector<bool> used(scene.shapes.size(), false);
  for (const ObjectDesc& o : scene.objects)
    if (o.shape >= 0 && static_cast<size_t>(o.shape) < used.size()) used[static_cast<size_t>(o.shape)] = true;
  for (size_t i = 0; i < scene.shapes.size(); ++i)
    if (used[i]) {
      const ShapeDesc& shape = scene.shapes[i];
      e.meshes += (shape.triangles ? shape.triangles : meshTriangles(shape, sampleProfile(shape))) * kBytesPerTriangle;
    }
  // Images: a texture's pyramid is 4/3 of its texels in float, 1 or 3 channels (while it
  // is read, the file's every channel in float besides); an environment map's pixels,
  // density and alias table 24 bytes a pixel (and the file read likewise).
  // (Each file is read once, each way it is read made into a pyramid once.)
  std::uint64_t moduleResident = 0, moduleAddressSpace = 0;
  std::set<std::pair<std::string, int>> seen;
  std::set<std::string> read;
  // An animated one's by the largest of its files over the run's frames (evenly sampled
  // beyond kSizedFrames), twice: the next frame's images are made while this frame's are
  // held.
  constexpr size_t kSizedFrames = 64;
  const std::vector<int>& runFrames = frames.empty() ? scene.frames.frames : frames;
  std::vector<int> sized;
  for (size_t k = 0; k < std::min(runFrames.size(), kSizedFrames); ++k)
    sized.push_back(runFrames[runFrames.size() <= kSizedFrames ? k : k * (runFrames.size() - 1) / (kSizedFrames - 1)]);
  if (sized.empty()) sized.push_back(1);
  for (const SceneAsset& a : sceneAssets(scene)) {
    moduleResident = image_module::kResidentNeeded, moduleAddressSpace = image_module::kAddressSpaceNeeded;
    ImageSize size;
    std::string file;
    for (int f : a.animated ? sized : std::vector<int>{sized.front()}) {
      ImageSize s;
      std::string name;
      try {
        name = a.fileAt(f);
      } catch (const SceneError&) {
        continue;  // (past an int: render refuses it)
      }
      if (readImageSize(name, s) && (file.empty() || static_cast<std::uint64_t>(s.width) * static_cast<std::uint64_t>(s.height) * static_cast<std::uint64_t>(s.channels) >
                                                       static_cast<std::uint64_t>(size.width) * static_cast<std::uint64_t>(size.height) * static_cast<std::uint64_t>(size.channels)))
        size = s, file = name;
    }
    if (file.empty()) continue;
    const std::uint64_t pixels = static_cast<std::uint64_t>(size.width) * static_cast<std::uint64_t>(size.height);
    const int kind = a.environment ? 2 : a.color && size.channels >= 3 ? 1 : 0;
    const std::uint64_t copies = a.animated ? 2 : 1;
    if (read.insert(file).second) e.images += pixels * static_cast<std::uint64_t>(size.channels) * sizeof(float);
    if (seen.insert({file, kind}).second) e.images += copies * (kind == 2 ? pixels * 24 : pixels * (kind == 1 ? 3 : 1) * sizeof(float) * 4 / 3);
  }
  e.images += e.images / 4;  // (OpenImageIO's own buffers while it decodes: measured 790 MB for a 4096² PNG's 637 MiB)
  e.resident = kProcessResident + e.buffers * 5 / 2 + e.meshes + e.images + moduleResident;
  e.addressSpace = kDeviceAddressSpace + e.buffers * 3 / 2 + e.meshes + e.images + moduleAddressSpace;
  return e;
}

void checkMemoryFits(const MemoryEstimate& need) {
  const std::optional<MemoryLimit> limit = memoryLimit();
  if (!limit) return;
  const bool addressSpace = limit->what == "ulimit -v";
  // A cgroup does not refuse an allocation, it kills the process: there the whole peak
  // must fit. Under ulimit -v a frame that cannot have its buffers waits for the one
  // before to be written: the minimum must.
  const std::uint64_t more = addressSpace ? need.addressSpace : need.resident > limit->used ? need.resident - limit->used : 0;
  if (more <= limit->headroom()) return;
  const std::uint64_t ask = ((limit->used + more) * 5 / 4 + (1 << 20) - 1) >> 20;  // a quarter more, in MiB
  throw ResourcesTooSmall("the task's resources are too small: it needs about " + memorySizeText(limit->used + more) +
                          (addressSpace ? " of address space" : "") + " (buffers " + memorySizeText(need.buffers) +
                          " a frame, meshes and BVH " + memorySizeText(need.meshes) +
                          (need.images ? ", textures " + memorySizeText(need.images) + " and OpenImageIO to read them" : "") + "), and " +
                          limit->what + " allows " +
                          memorySizeText(limit->bytes) +
                          (addressSpace ? ": give it an address-space limit (ulimit -v) of at least " + std::to_string(ask << 10) + " KiB"
                                        : ": give the task at least " + std::to_string(ask) + " MiB (Slurm: --mem=" + std::to_string(ask) + "M)") +
                          "; another attempt under the same limit fails the same way");
}

namespace {
/// The part of the SLERP from `from` to `to` that does not depend on where between them,
/// for the decoder's normals of moving instances (surface_decode.cpp), in the float
/// arithmetic it had there: computed once per frame instead of once per lane.
SlerpArc slerpArc(const glm::quat& from, const glm::quat& to) {
  const float a0 = from.w, a1 = from.x, a2 = from.y, a3 = from.z;
  float b0 = to.w, b1 = to.x, b2 = to.y, b3 = to.z;
  float d = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3;
  if (d < 0) b0 = -b0, b1 = -b1, b2 = -b2, b3 = -b3, d = -d;
  SlerpArc arc;
  arc.to = glm::quat(b0, b1, b2, b3);
  arc.linear = d > 0.9995f;
  if (!arc.linear) arc.theta = std::acos(d), arc.sinTheta = std::sin(arc.theta);
  return arc;
}

}  // namespace

std::string outOfMemoryMessage(const RenderSettings& rs) {
  const std::uint64_t one = framebufferBytes(rs);
  return "cannot allocate the buffers of a " + std::to_string(rs.width) + "x" + std::to_string(rs.height) + " frame: it needs " +
         memorySizeText(one) + " (" + std::to_string(one / (static_cast<std::uint64_t>(rs.width) * static_cast<std::uint64_t>(rs.height))) +
         " bytes a pixel)" + memoryLimitsNote();
}


struct Renderer::Impl {
  SceneDesc scene;
  RenderOptions options;
  std::unique_ptr<EmbreeAccel> accel;
  std::vector<TriangleMesh> meshes;  // per shape (empty when unused)
  std::vector<int> objectMesh;       // object → index into meshes
  std::vector<int> objectSolid;      // object → solidOrientation of its shape
  TracerScene tracer;
  SceneMaps maps;               // the materials' textures (OpenImageIO's, when any)
  EnvironmentMap environment;   // scene.environment's map, when enabled
  double environmentSeconds = 0;
  // Animated textures (a frame token in the file's name) are read for each frame they
  // change in; the still ones once. Counted over every frame for assetStats.
  bool animatedMaps = false, animatedEnvironment = false;
  std::optional<int> mapsFrame, environmentFrame;
  int textureFiles = 0;
  double textureSeconds = 0;
  ShadingKernel kernel;
  tbb::task_arena arena;
  double buildSeconds = 0;

  FrameData prepare(int frame);
  /// The materials' maps for `frame`, and the constants they set: each textured
  /// parameter's at its texture's mean (so the materials, their table, the shadow flags).
  void bindMaps(int frame);
  /// scene.environment's map, read through the image module (OpenImageIO), and its
  /// distribution: once per Renderer, or once per frame for an animated one.
  void loadEnvironment(int frame);
  /// prepare()'s textures and environment for `frame`: read again where they follow the
  /// frame and it is another. A file that no longer reads fails the frame (RenderError).
  void followFrame(int frame);
  /// Motion blur: the camera's steps over the shutter, and an Embree instance per
  /// stretch of each object that moves (its static instance then left out).
  void addShutterMotion(int frame, FrameData& fd, std::vector<bool>& visible) const;
  /// Under `path`: the emitting objects that hold still in this frame, as lights.
  void addEmitters(const FrameState& state, const std::vector<bool>& still, FrameData& fd) const;
  /// The motion pass: every object and the camera at this frame and the next.
  void addMotionPass(int frame, const FrameState& state, FrameData& fd) const;
};

void Renderer::Impl::loadEnvironment(int frame) {
  const auto start = std::chrono::steady_clock::now();
  environment = readEnvironmentMap(scene, frame);
  environmentFrame = frame;
  tracer.environment = &environment;
  tracer.environmentSamples = scene.environment.samples;
  tracer.randomLights = true;  // (its samples under `direct` draw random numbers)
  environmentSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Renderer::Impl::bindMaps(int frame) {
  TracerScene& t = tracer;
  // A failure part way leaves `maps` with images moved out: drop them all, so that the
  // next frame reads every file afresh.
  SceneMaps next;
  try {
    next = makeSceneMaps(scene, frame, mapsFrame ? &maps : nullptr);
  } catch (...) {
    maps = SceneMaps{};
    mapsFrame.reset();
    throw;
  }
  maps = std::move(next);
  mapsFrame = frame;
  textureFiles += maps.files, textureSeconds += maps.openSeconds;
  t.materials.clear();
  for (size_t k = 0; k < scene.materials.size(); ++k) t.materials.push_back(makeMaterial(materialAtMeans(scene.materials[k], maps.materials[k])));
  t.materials.push_back(makeMaterial(MaterialDesc{}));  // for objects that name none
  t.textures = maps.images.empty() ? nullptr : &maps.images;
  t.maps = maps.materials;
  t.materialTable = makeMaterialTable(t.materials);
  t.emissive = t.shadowsThrough = false;
  for (const Material& m : t.materials) t.emissive |= m.emission.x > 0 || m.emission.y > 0 || m.emission.z > 0;
  for (const Material& m : t.materials) t.shadowsThrough |= (!t.path && m.transmission) || m.opacity < 1;
}

void Renderer::Impl::followFrame(int frame) {
  try {
    if (animatedMaps && mapsFrame != frame) bindMaps(frame);
    if (animatedEnvironment && environmentFrame != frame) loadEnvironment(frame);
  } catch (const SceneError& e) {
    // render found this frame's files before its first frame (their headers): one is gone
    // or changed since, or does not decode.
    throw RenderError(std::string(e.what()) + " (the file of frame " + std::to_string(frame) + ")");
  }
}

Renderer::Renderer(const SceneDesc& scene, const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = scene;
  if (!cameraRollBuilt(m.scene.camera, m.scene.fps)) buildCameraRoll(m.scene.camera, m.scene.fps);  // evaluated every frame
  m.options = options;
  m.arena.initialize(options.threads > 0 ? options.threads : availableCpus());
  m.kernel = selectShadingKernel(options.shadingIsa);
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
    m.objectSolid.push_back(solidOrientation(scene.shapes[s]));
    m.accel->addInstance(accelMesh[s]);
  }
  if (scene.ground.enabled) m.accel->setGround({static_cast<float>(scene.ground.height), m.kernel.groundHits, m.kernel.groundBlocks});

  TracerScene& t = m.tracer;
  t.accel = m.accel.get();
  t.path = scene.render.integrator == Integrator::Path;  // (bindMaps' shadow flag reads it)
  // Textures first: a textured parameter's constant is its texture's mean. Animated ones
  // wait for their frame (prepare), the still ones among them too: the first frame reads
  // them, and the frames after take them over.
  for (const SceneAsset& a : sceneAssets(scene)) (a.environment ? m.animatedEnvironment : m.animatedMaps) |= a.animated;
  if (!m.animatedMaps) {
    m.bindMaps(scene.frames.frames.empty() ? 1 : scene.frames.frames.front());
  } else {
    for (const MaterialDesc& d : scene.materials) t.materials.push_back(makeMaterial(d));
    t.materials.push_back(makeMaterial(MaterialDesc{}));
  }
  if (scene.environment.enabled && !m.animatedEnvironment) m.loadEnvironment(0);
  t.leanClosures = !t.path && !scene.environment.enabled;  // (the environment's samples read whole closures)
  for (const LightDesc& l : scene.lights) {
    t.lights.push_back(makeLight(l));
    t.randomLights |= l.type == LightType::Area;
  }
  t.background = {glm::vec3(scene.background.top), glm::vec3(scene.background.bottom)};
  t.ambient = glm::vec3(scene.ambient);
  t.ground = scene.ground.enabled;
  t.groundHeight = static_cast<float>(scene.ground.height);
  t.groundMaterial = scene.ground.material;
  t.checkerMaterial = scene.ground.checkerMaterial;
  t.checkerSize = static_cast<float>(scene.ground.checkerSize);
  const RenderSettings& rs = scene.render;
  t.width = rs.width;
  t.height = rs.height;
  t.samples = rs.samples;
  t.maxDepth = rs.maxDepth;
  t.seed = rs.seed;
  t.passes = rs.passes;
  t.depthSky = static_cast<float>(rs.depthSky);
  if (rs.cryptomatte.any()) {
    // The ids the film records, by object id (0: the ground) and by material index.
    const CryptomatteNames names = cryptomatteNames(scene);
    t.cryptomatteRanks = rs.cryptomatte.levels;
    for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
      if (rs.cryptomatte.has(k))
        for (const std::string& name : names.of(k)) t.cryptomatteIds[static_cast<size_t>(k)].push_back(std::bit_cast<std::uint32_t>(cryptomatteId(name)));
  }
  t.transparentFilm = rs.filmTransparent;
  t.lightSampling = rs.lightSampling;
  t.clamp = static_cast<float>(rs.clamp);
  t.noiseThreshold = static_cast<float>(rs.noiseThreshold);
  t.minSamples = rs.minSamples > 0 ? rs.minSamples : std::min(rs.samples, std::max(4, rs.samples / 8));
  // One stratified pattern (correlated multi-jitter) for all pixels, shifted per pixel
  // by a hash (Cranley-Patterson rotation): the strata stay, at two hashes per pixel.
  const auto S = static_cast<std::uint32_t>(rs.samples);
  const auto patternSeed = static_cast<std::uint32_t>(hashCoords(rs.seed, 0x5eed));
  for (std::uint32_t s = 0; s < S; ++s) t.samplePattern.push_back(correlatedMultiJitter(s, S, patternSeed));
  // Shutter times: one per stratum of [0, 1), jittered (the pixel pattern already
  // scrambles which sample index falls where in the pixel).
  if (rs.motionBlur)
    for (std::uint32_t s = 0; s < S; ++s)
      t.timePattern.push_back(std::min(0x1.fffffep-1f, (static_cast<float>(s) + hashToFloat(hashCoords(rs.seed, 0x74696d65, s))) /
                                                           static_cast<float>(S)));
  m.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Renderer::~Renderer() = default;

double Renderer::buildSeconds() const { return impl_->buildSeconds; }
int Renderer::threads() const { return impl_->arena.max_concurrency(); }
const std::string& Renderer::shadingIsa() const { return impl_->kernel.isa; }

AssetStats Renderer::assetStats() const {
  const Impl& m = *impl_;
  AssetStats a;
  a.textures = m.textureFiles, a.textureBytes = m.maps.bytes(), a.textureSeconds = m.textureSeconds;
  a.environment = m.tracer.environment != nullptr;
  a.environmentWidth = m.environment.width, a.environmentHeight = m.environment.height;
  a.environmentSeconds = m.environmentSeconds;
  return a;
}

FrameData Renderer::Impl::prepare(int frame) {
  followFrame(frame);
  const FrameState state = evaluate(scene, frame);
  FrameData fd;
  fd.frame = frame;
  fd.camPos = glm::vec3(state.camera.position);
  fd.camForward = glm::vec3(state.camera.forward);
  fd.camRight = glm::vec3(state.camera.right);
  fd.camUp = glm::vec3(state.camera.up);
  fd.tanHalfFov = static_cast<float>(std::tan(state.camera.fovDegrees * kPi / 360));
  fd.aspect = static_cast<float>(scene.render.width) / static_cast<float>(scene.render.height);
  fd.aperture = static_cast<float>(state.camera.apertureRadius);
  fd.focusDistance = static_cast<float>(state.camera.focusDistance);
  // Debian's Embree aborts the process on NaN/inf ray data: refuse such a frame here.
  if (const auto problem = frameProblem(scene, state)) throw RenderError(problem->loc.str() + ": " + problem->message);
  std::vector<glm::mat4> transforms;
  std::vector<bool> visible;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const glm::dmat4& w = state.objects[i].worldFromObject;
    // A zero scale makes the object vanish for this frame: its transform has no inverse,
    // so Embree never sees it. A negative one mirrors it; the inverse transpose keeps
    // its normals outward.
    visible.push_back(isVisible(state.objects[i]));
    transforms.emplace_back(visible.back() ? glm::mat4(w) : glm::mat4(1));
    FrameInstance inst;
    inst.normalFromObject = toMat3(visible.back() ? glm::mat3(glm::transpose(glm::inverse(glm::dmat3(w)))) : glm::mat3(1));
    inst.worldFromObject = toMat3(glm::mat3(glm::dmat3(w)));
    inst.mesh = &meshes[static_cast<size_t>(objectMesh[i])];
    inst.material = scene.objects[i].material >= 0 ? scene.objects[i].material : static_cast<int>(tracer.materials.size()) - 1;
    inst.id = static_cast<float>(i + 1);
    inst.solid = tracer.materials[static_cast<size_t>(inst.material)].thinWalled ? 0 : objectSolid[i];
    inst.object = static_cast<int>(i);
    fd.instances.push_back(inst);
  }
  if (scene.render.passes.has(Pass::Motion) || scene.render.passes.has(Pass::Vectors)) addMotionPass(frame, state, fd);
  if (scene.render.motionBlur) addShutterMotion(frame, fd, visible);
  if (tracer.path && tracer.emissive) addEmitters(state, visible, fd);
  accel->setTransforms(transforms, visible, fd.motions);
  return fd;
}

void Renderer::Impl::addEmitters(const FrameState& state, const std::vector<bool>& still, FrameData& fd) const {
  fd.emitterOfObject.assign(scene.objects.size(), -1);
  double total = 0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Material& material = tracer.materials[static_cast<size_t>(fd.instances[i].material)];
    const glm::vec3 e = material.emission;
    if (!still[i] || !(e.x > 0 || e.y > 0 || e.z > 0)) continue;
    const glm::dmat4& w = state.objects[i].worldFromObject;
    const TriangleMesh& mesh = *fd.instances[i].mesh;
    Emitter em;
    em.emission = e;
    double area = 0;
    std::vector<double> areas;
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::dvec3 a(w * glm::dvec4(mesh.positions[t.x], 1)), b(w * glm::dvec4(mesh.positions[t.y], 1)),
          c(w * glm::dvec4(mesh.positions[t.z], 1));
      areas.push_back(0.5 * glm::length(glm::cross(b - a, c - a)));
      area += areas.back();
      em.corner.emplace_back(a), em.edge1.emplace_back(b - a), em.edge2.emplace_back(c - a);
    }
    if (!(area > 0)) continue;
    buildAliasTable(areas, area, em.keep, em.alias);
    em.area = static_cast<float>(area);
    em.pick = static_cast<float>(area * (e.x + e.y + e.z));
    total += em.pick;
    fd.emitterOfObject[i] = static_cast<int>(fd.emitters.size());
    fd.emitters.push_back(std::move(em));
  }
  for (Emitter& em : fd.emitters) em.pick = static_cast<float>(em.pick / total);
}

void Renderer::Impl::addMotionPass(int frame, const FrameState& state, FrameData& fd) const {
  // The neighbours' frames, wherever they lie: a track holds its first and last keys'
  // values beyond them, and a frame outside the scene's range (a handle) is evaluated
  // like any other.
  const FrameState next = evaluate(scene, frame + 1);
  const double aspect = static_cast<double>(scene.render.width) / scene.render.height;
  // Imath's row-vector matrices, transposed into glm's column-vector ones.
  auto ndc = [&](const CameraState& c) {
    const RowMatrix m = cameraProjection(c, aspect).worldToNDC;
    Mat4 out;
    for (size_t i = 0; i < 4; ++i)
      for (size_t j = 0; j < 4; ++j) out.m[i][j] = static_cast<float>(m[i][j]);
    return out;
  };
  auto mat = [](const glm::dmat4& w) {
    Mat4 out;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) out.m[c][r] = static_cast<float>(w[c][r]);
    return out;
  };
  fd.ndcNow = ndc(state.camera);
  fd.ndcNext = ndc(next.camera);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    fd.objectNow.push_back(mat(state.objects[i].worldFromObject));
    fd.objectNext.push_back(mat(next.objects[i].worldFromObject));
  }
  if (!scene.render.passes.has(Pass::Vectors)) return;
  const FrameState previous = evaluate(scene, frame - 1);
  fd.ndcPrevious = ndc(previous.camera);
  for (size_t i = 0; i < scene.objects.size(); ++i) fd.objectPrevious.push_back(mat(previous.objects[i].worldFromObject));
}

void Renderer::Impl::addShutterMotion(int frame, FrameData& fd, std::vector<bool>& visible) const {
  const MotionBlurSettings& blur = *scene.render.motionBlur;
  const double open = blur.openAt(frame), close = blur.closeAt(frame);
  fd.shutterOpen = true;
  auto fail = [](const FrameProblem& p, double frameTime) {
    char when[64];
    std::snprintf(when, sizeof when, " (at frame %.10g, in the shutter)", frameTime);
    throw RenderError(p.loc.str() + ": " + p.message + when);
  };
  const CameraMotion camera = cameraMotion(scene, open, close);
  if (camera.moves())
    for (size_t k = 0; k < camera.steps.size(); ++k) {
      const CameraState& c = camera.steps[k];
      if (const auto problem = cameraProblem(scene, c)) fail(*problem, open + (close - open) * static_cast<double>(k) / static_cast<double>(camera.steps.size() - 1));
      fd.cameraSteps.push_back(CameraStep{glm::vec3(c.position), glm::vec3(c.forward), glm::vec3(c.right), glm::vec3(c.up),
                                          static_cast<float>(std::tan(c.fovDegrees * kPi / 360)),
                                          static_cast<float>(c.apertureRadius), static_cast<float>(c.focusDistance)});
    }
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectMotion motion = objectMotion(scene, i, open, close);
    if (!motion.moves) continue;  // the frame's static instance
    visible[i] = false;
    const glm::dvec3 pivot = scene.objects[i].pivot;
    for (const MotionSegment& seg : motion.segments) {
      MovingInstance m;
      m.object = static_cast<int>(i);
      m.start = static_cast<float>(seg.start);
      m.end = static_cast<float>(seg.end);
      if (!(m.end > m.start)) continue;  // a stretch too short for a float's shutter time
      for (size_t k = 0; k < seg.steps.size(); ++k) {
        const ObjectState& o = seg.steps[k];
        if (const auto problem = objectProblem(scene, i, o))
          fail(*problem, open + (close - open) * (seg.start + (seg.end - seg.start) * static_cast<double>(k) / static_cast<double>(seg.steps.size() - 1)));
        // x ↦ (t + p) + R · (s ∘ x − s ∘ p): the pivot as Embree's shift and translation.
        m.steps.push_back(MotionStep{glm::quat(o.rotation), glm::vec3(o.scale), glm::vec3(-o.scale * pivot), glm::vec3(o.translation + pivot)});
      }
      for (size_t k = 0; k + 1 < m.steps.size(); ++k) m.arcs.push_back(slerpArc(m.steps[k].rotation, m.steps[k + 1].rotation));
      FrameInstance inst = fd.instances[i];
      inst.motion = static_cast<int>(fd.motions.size());
      fd.instances.push_back(inst);
      fd.motions.push_back(std::move(m));
    }
  }
}

Framebuffer Renderer::newFramebuffer() const {
  const RenderSettings& rs = impl_->scene.render;
  Framebuffer fb;
  fb.width = rs.width;
  fb.height = rs.height;
  const size_t n = fb.pixelCount();
  try {
    fb.rgba.assign(4 * n, 0.0f);
    for (const PassInfo& info : kPasses)
      if (rs.passes.has(info.pass)) fb.pass(info.pass).assign(static_cast<size_t>(info.components) * n, 0.0f);
    for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
      if (rs.cryptomatte.has(k)) fb.crypto(k).reset(rs.cryptomatte.levels, n);  // ranks made as pixels reach them
  } catch (const std::bad_alloc&) {
    throw ResourceError(outOfMemoryMessage(rs));
  }
  return fb;
}

Framebuffer Renderer::render(int frame, FrameStats* stats, const std::atomic<bool>* cancel) {
  Framebuffer fb = newFramebuffer();
  renderInto(frame, fb, stats, cancel, nullptr);
  return fb;
}

void Renderer::renderInto(int frame, Framebuffer& fb, FrameStats* stats, const std::atomic<bool>* cancel, RowProgress* rows) {
  Impl& m = *impl_;
  // Whatever ends this call early (a bad camera, a cancel), a writer waiting on the rows
  // learns that the frame will not come.
  struct Abandon {
    RowProgress* rows;
    ~Abandon() {
      if (rows) rows->abandon();
    }
  } abandon{rows};
  const auto start = std::chrono::steady_clock::now();
  const RenderSettings& rs = m.scene.render;
  const size_t n = static_cast<size_t>(rs.width) * static_cast<size_t>(rs.height);
  bool fits = fb.width == rs.width && fb.height == rs.height && fb.rgba.size() == 4 * n;
  for (const PassInfo& info : kPasses)
    fits &= fb.pass(info.pass).size() == (rs.passes.has(info.pass) ? static_cast<size_t>(info.components) * n : 0);
  for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
    fits &= fb.crypto(k).ranks() == (rs.cryptomatte.has(k) ? rs.cryptomatte.levels : 0) &&
            (fb.crypto(k).empty() || fb.crypto(k).pixels() == n);
  if (!fits)
    throw RenderError("renderInto: the framebuffer does not have this scene's size and passes (use newFramebuffer)");
  // The film writes only the ranks a pixel reached: a framebuffer rendered into before
  // starts again without ranks (a fresh one is left alone: its writer may be reading it).
  for (CryptomattePlanes& planes : fb.cryptomatte) planes.clear();
  const FrameData fd = m.prepare(frame);
  const int tile = std::max(kBlock, (m.options.tileSize / kBlock) * kBlock);
  const int tilesX = (rs.width + tile - 1) / tile, tilesY = (rs.height + tile - 1) / tile;
  std::atomic<std::uint64_t> cameraRays{0}, shadowRays{0}, secondaryRays{0};
  std::atomic<bool> cancelled{false};
  // Tiles are handed out in order, top row of tiles first, to whichever thread is free,
  // so rows become final from the top down (RowProgress). A tile's pixels do not depend
  // on which thread renders it or when.
  std::atomic<int> nextTile{0};
  std::vector<std::atomic<int>> tilesDoneInRow(static_cast<size_t>(tilesY));
  std::mutex rowsMutex;
  int firstOpenRow = 0;  // of tiles; guarded by rowsMutex
  auto tileDone = [&](int t) {
    const int row = t / tilesX;
    if (tilesDoneInRow[static_cast<size_t>(row)].fetch_add(1) + 1 != tilesX || !rows) return;
    std::lock_guard lock(rowsMutex);
    while (firstOpenRow < tilesY && tilesDoneInRow[static_cast<size_t>(firstOpenRow)].load() == tilesX) ++firstOpenRow;
    rows->advance(std::min(rs.height, firstOpenRow * tile));
  };
  auto renderTile = [&](int t) {
    const int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
    const int x1 = std::min(x0 + tile, rs.width), y1 = std::min(y0 + tile, rs.height);
    FrameStats local;
    m.kernel.renderTile(m.tracer, fd, TileRect{x0, y0, x1, y1}, fb, local);
    cameraRays += local.cameraRays;
    shadowRays += local.shadowRays;
    secondaryRays += local.secondaryRays;
  };
  const int tiles = tilesX * tilesY;
  m.arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, m.arena.max_concurrency(), 1),
        [&](const tbb::blocked_range<int>&) {
          for (int t = nextTile++; t < tiles; t = nextTile++) {
            if (cancel && cancel->load(std::memory_order_relaxed)) {
              cancelled = true;
              return;
            }
            renderTile(t);
            tileDone(t);
          }
        },
        tbb::simple_partitioner());
  });
  if (cancelled) throw RenderCancelled{};
  abandon.rows = nullptr;  // every row advanced
  if (stats) {
    stats->cameraRays = cameraRays;
    stats->shadowRays = shadowRays;
    stats->secondaryRays = secondaryRays;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
}

struct RendererInternals {
  static Renderer::Impl& of(Renderer& r) { return *r.impl_; }
};

std::unique_ptr<RayLog> captureRays(Renderer& renderer, int frame) {
  auto log = std::make_unique<RayLog>();
  auto& m = RendererInternals::of(renderer);
  m.accel->setCapture(log.get());
  try {
    renderer.render(frame);
  } catch (...) {
    m.accel->setCapture(nullptr);
    throw;
  }
  m.accel->setCapture(nullptr);
  return log;
}

double replayRays(Renderer& renderer, int frame, const RayLog& log, std::uint64_t* rays) {
  auto& m = RendererInternals::of(renderer);
  m.prepare(frame);  // the frame's instance transforms
  std::atomic<std::uint64_t> count{0};
  const auto start = std::chrono::steady_clock::now();
  m.arena.execute([&] {
    auto cast = [&](const std::vector<RayPacket>& packets, bool shadow, bool coherent) {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, packets.size(), 64), [&](const tbb::blocked_range<size_t>& r) {
        std::uint64_t n = 0;
        for (size_t i = r.begin(); i < r.end(); ++i) {
          // Embree writes into the packet: cast a copy (a memcpy, as a renderer's own
          // ray generation would write it).
          if (shadow) {
            RayPacket rays = packets[i];
            std::int32_t blocked[kPacketSize];
            m.accel->occluded(rays, blocked);
          } else {
            RayHitPacket packet;
            packet.ray = packets[i];
            m.accel->intersect(packet, coherent);
          }
          for (int k = 0; k < kPacketSize; ++k) n += packets[i].valid[k] != 0;
        }
        count += n;
      });
    };
    cast(log.camera, false, true);
    cast(log.shadow, true, false);
    cast(log.secondary, false, false);
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (rays) *rays = count;
  return seconds;
}

}  // namespace spindle
