#include "spindle/sequence/scene_check.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "spindle/animation/animation.h"
#include "spindle/error.h"
#include "spindle/image/image_io.h"
#include "spindle/image/image_size.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/sequence/output_path.h"
#include "spindle/support/constants.h"
#include "trace/environment.h"
#include "trace/material_maps.h"

namespace spindle {

namespace {

constexpr double kHalfMax = 65504;  // the largest finite half
/// `scene` if its camera's roll is built, else a copy in `storage` with it built.
const SceneDesc& withCameraRoll(const SceneDesc& scene, SceneDesc& storage) {
  if (cameraRollBuilt(scene.camera, scene.fps)) return scene;
  storage = scene;
  buildCameraRoll(storage.camera, storage.fps);
  return storage;
}

/// f(keys) for the keys of each of the camera's tracks, then of an object's.
template <class F>
void forEachCameraKeys(const CameraDesc& c, F&& f) {
  f(c.position.keys), f(c.lookAt.keys), f(c.orientation.keys), f(c.up.keys), f(c.fov.track.keys), f(c.apertureRadius.track.keys);
  if (c.focusDistance) f(c.focusDistance->track.keys);
}
template <class F>
void forEachObjectKeys(const ObjectDesc& o, F&& f) {
  f(o.rotation.keys), f(o.translation.keys), f(o.scale.keys);
}

/// A frame number as the messages write it: 12, 3.5.
std::string frameText(double f) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", f);
  return text;
}
}  // namespace

std::vector<std::string> checkSceneImages(const SceneDesc& scene, const std::vector<int>& frames) {
  // Read as render reads them (through OpenImageIO, loaded for a scene that has some):
  // the first frame's files, then each further frame's animated ones (the still images
  // taken over, not read again).
  const bool animated = hasAnimatedAssets(scene);
  const std::vector<int> first{frames.empty() ? 1 : frames.front()};
  const std::vector<int>& read = animated ? frames : first;
  if (animated) checkAnimatedAssets(scene, read);  // (a missing file named with its frame)
  SceneMaps maps;
  for (size_t k = 0; k < read.size(); ++k) {
    try {
      SceneMaps next = makeSceneMaps(scene, read[k], k ? &maps : nullptr);
      maps = std::move(next);
    } catch (const SceneError& e) {
      if (!animated) throw;
      throw SceneError(e.loc(), e.message() + " (frame " + std::to_string(read[k]) + ")");
    }
  }
  std::vector<std::string> warnings;
  if (scene.environment.enabled) {
    float peak = 0;
    for (int f : scene.environment.animated ? read : first) {
      const EnvironmentMap env = readEnvironmentMap(scene, f);
      if (!env.rgb.empty()) peak = std::max(peak, *std::max_element(env.rgb.begin(), env.rgb.end()));
    }
    if (scene.render.exrPixelType == ExrPixelType::Half && peak > kHalfMax)
      warnings.push_back(scene.environment.loc.str() + ": the environment reaches " + std::to_string(peak) +
                         " (map x intensity): a half channel holds at most 65504, so where it is seen directly the EXR's colour is +inf "
                         "(render.exr.pixel_type: float keeps it)");
  }
  return warnings;
}

void checkAnimatedAssets(const SceneDesc& scene, const std::vector<int>& frames) {
  for (const SceneAsset& a : sceneAssets(scene)) {
    if (!a.animated) continue;
    for (int f : frames) {
      const std::string file = a.fileAt(f);
      std::error_code ec;
      const bool folder = std::filesystem::is_directory(file, ec);
      std::ifstream in(file, std::ios::binary);
      if (folder || !in)
        throw SceneError(a.loc, a.what + ": frame " + std::to_string(f) + " reads '" + file + "', which " +
                                    (folder ? "is a folder" : errno == ENOENT ? "does not exist" : std::string("cannot be opened: ") + std::strerror(errno)));
      // What its header says (PNG, EXR, PNM/PFM, HDR; other formats are read at the frame).
      ImageSize size;
      if (!readImageSize(file, size)) continue;
      const bool normals = a.normals;
      if (normals && size.channels < 3)
        throw SceneError(a.loc, a.what + ": frame " + std::to_string(f) + "'s texture '" + file + "' has " + std::to_string(size.channels) +
                                    " channel(s); a normal map needs 3 (x, y, z as red, green, blue)");
      if (a.color && !normals && size.channels == 2)
        throw SceneError(a.loc, a.what + ": frame " + std::to_string(f) + "'s image '" + file + "' has 2 channels; a colour needs 1 (grey), 3 or 4");
    }
  }
}

void checkRenderable(const SceneDesc& scene) {
  std::vector<ImageFormat> formats;
  try {
    formats = outputFormats(scene.output, "");
    checkFramesFit(scene.output, scene.frames.frames.size());
    checkNativePath(scene.output);
  } catch (const UsageError& e) {
    throw SceneError(scene.outputLoc, e.what());
  }
  for (ImageFormat f : formats) prepareWriter(f, scene.render);

  // DWA is an EXR setting: its module is needed whenever EXR frames are written, -o too.
  prepareWriter(ImageFormat::Exr, scene.render);

  // Every frame of the range (evenly sampled beyond kMaxCheckedFrames) for the whole
  // scene; then the frames where one track could spike (its keys inside the range, a
  // Catmull-Rom track's turning points) for the camera or the one object that owns it:
  // a spike at one key is caught however the range is sampled, and the work grows with
  // objects + keys, not with their product (25,000 objects took 72 s as frames x objects).
  const std::vector<int>& frames = scene.frames.frames;
  std::vector<double> whole;
  const size_t n = frames.size(), sampled = std::min(n, kMaxCheckedFrames);
  for (size_t k = 0; k < sampled; ++k) whole.push_back(frames[sampled < 2 ? 0 : k * (n - 1) / (sampled - 1)]);
  const auto range = std::minmax_element(frames.begin(), frames.end());
  // With motion blur, a frame sees the scene over its whole shutter: its ends too.
  const auto& blur = scene.render.motionBlur;
  const double lo = blur ? blur->openAt(*range.first) : *range.first, hi = blur ? blur->closeAt(*range.second) : *range.second;
  if (blur)
    for (size_t k = 0, m = whole.size(); k < m; ++k) whole.push_back(blur->openAt(whole[k])), whole.push_back(blur->closeAt(whole[k]));
  // The frames of the keys inside the range.
  auto keyFrames = [&](std::vector<double>& into) {
    return [&, out = &into](const auto& keys) {
      for (const auto& key : keys) {
        const double f = key.time * scene.fps + 1;
        if (f >= lo && f <= hi) out->push_back(f);
      }
    };
  };
  // Where a Catmull-Rom track overshoots its keys the most (between keys), when a
  // frame's shutter is open then; the frames are looked up only with motion blur.
  const std::set<int> rendered = blur ? std::set<int>(frames.begin(), frames.end()) : std::set<int>();
  // Between two turning points the track is monotone, so the most a shutter sees of it
  // is at the turning point, if a shutter holds it, else at the shutter end nearest it:
  // the last to close before it and the first to open after it.
  auto extremes = [&](const VectorTrack& track, std::vector<double>& into) {
    if (!blur) return;
    const double before = blur->openAt(0), S = blur->shutter;  // frame g's shutter: [g + before, g + before + S]
    for (double t : vectorTrackExtremes(track)) {
      const double f = t * scene.fps + 1;
      bool seen = false;
      for (double g = std::ceil(f - before - S); g <= f - before && !seen; ++g) seen = rendered.count(static_cast<int>(g)) > 0;
      if (seen) into.push_back(f);
      if (auto it = rendered.upper_bound(static_cast<int>(std::floor(f - before - S))); it != rendered.begin())
        into.push_back(blur->closeAt(*std::prev(it)));
      if (auto it = rendered.lower_bound(static_cast<int>(std::ceil(f - before))); it != rendered.end())
        into.push_back(blur->openAt(*it));
    }
  };
  // With the camera's roll built once.
  SceneDesc rolled;
  const SceneDesc* evaluated = &withCameraRoll(scene, rolled);
  auto fail = [](double f, const FrameProblem& problem) { throw SceneError(problem.loc, "frame " + frameText(f) + ": " + problem.message); };
  for (double f : whole)
    if (const auto problem = frameProblem(*evaluated, evaluate(*evaluated, f))) fail(f, *problem);

  std::vector<double> cameraFrames;
  const CameraDesc& camera = evaluated->camera;
  extremes(camera.position, cameraFrames);
  extremes(camera.lookAt, cameraFrames);
  forEachCameraKeys(camera, keyFrames(cameraFrames));
  for (double f : cameraFrames)
    if (const auto problem = cameraProblem(*evaluated, evaluateCamera(camera, scene.timeOfFrame(f), scene.fps))) fail(f, *problem);

  std::vector<double> objectFrames;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDesc& o = scene.objects[i];
    objectFrames.clear();
    extremes(o.translation, objectFrames);
    extremes(o.scale, objectFrames);
    forEachObjectKeys(o, keyFrames(objectFrames));
    for (double f : objectFrames) {
      const ObjectState state = evaluateObject(o, scene.timeOfFrame(f));
      if (!isVisible(state)) continue;
      if (const auto problem = objectProblem(scene, i, state)) fail(f, *problem);
    }
  }
}

void checkFrames(const SceneDesc& scene, const std::vector<int>& frames) {
  SceneDesc rolled;
  const SceneDesc* evaluated = &withCameraRoll(scene, rolled);
  const auto& blur = scene.render.motionBlur;
  auto check = [&](int frame, double at) {
    if (const auto problem = frameProblem(*evaluated, evaluate(*evaluated, at))) {
      const std::string when = at != frame ? " (at frame " + frameText(at) + ", in the shutter)" : "";
      throw SceneError(problem->loc, "frame " + std::to_string(frame) + ": " + problem->message + when);
    }
  };
  for (int f : frames) {
    check(f, f);
    if (blur) check(f, blur->openAt(f)), check(f, blur->closeAt(f));
  }
}

namespace {

/// The span of frames between a track's first and last keys; false if it has fewer than two.
template <class Keys>
bool keySpan(const Keys& keys, double fps, double& first, double& last) {
  if (keys.size() < 2) return false;
  first = keys.front().time * fps + 1, last = keys.back().time * fps + 1;
  return true;
}

/// Consecutive keys that a track taking the short way between orientations (slerp, nlerp,
/// squad) does not turn as written: axis + angle keys about one axis (0 -> 270 runs
/// backwards as -90, 0 -> 21600, 60 turns, does not turn), and euler keys written more
/// than 180° apart in some angle.
void longTurns(const RotationTrack& track, const std::string& owner, double fps, std::vector<std::string>& warnings) {
  const RotationInterpolation i = track.interpolation;
  if (i != RotationInterpolation::Slerp && i != RotationInterpolation::Nlerp && i != RotationInterpolation::Squad) return;
  const char* name = i == RotationInterpolation::Slerp ? "slerp" : i == RotationInterpolation::Nlerp ? "nlerp" : "squad";
  for (size_t k = 1; k < track.keys.size(); ++k) {
    const RotationKey &a = track.keys[k - 1], &b = track.keys[k];
    const std::string keys = owner + " keys " + std::to_string(k) + "-" + std::to_string(k + 1) + " (frames " + frameText(a.time * fps + 1) +
                             "-" + frameText(b.time * fps + 1) + ")";
    const std::string advice = "; interpolation: axis_angle turns as written (or add keys under 180 degrees apart)";
    if (a.axis && b.axis && glm::length(*a.axis - *b.axis) <= 1e-9) {
      const double written = (b.angleRadians - a.angleRadians) / kRadiansPerDegree;
      // The turn slerp takes: from the first key to the second, or to its negation where
      // they are more than a half turn apart (the short arc), about the keys' axis; read
      // off the quaternions themselves, as exactly ±180° is decided by their rounding.
      const glm::dquat to = glm::dot(a.q, b.q) < 0 ? -b.q : b.q;
      const glm::dquat r = glm::conjugate(a.q) * to;
      const double taken = 2 * std::atan2(glm::dot(glm::dvec3(r.x, r.y, r.z), *a.axis), r.w) / kRadiansPerDegree;
      if (std::abs(taken - written) <= 1e-9 * std::max(1.0, std::abs(written))) continue;
      warnings.push_back(b.loc.str() + ": " + keys + " turn " + frameText(written) + " degrees about one axis as written, but " + name +
                         " takes the short way: " + (std::abs(taken) < 1e-9 ? std::string("it does not turn at all") : frameText(taken) + " degrees") +
                         advice);
    } else if (a.eulerRadians && b.eulerRadians) {
      const glm::dvec3 d = (*b.eulerRadians - *a.eulerRadians) / kRadiansPerDegree;
      const double written = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
      if (written <= 180) continue;
      const double taken = 2 * std::acos(std::min(1.0, std::abs(glm::dot(a.q, b.q)))) / kRadiansPerDegree;
      warnings.push_back(b.loc.str() + ": " + keys + " have euler angles written " + frameText(written) + " degrees apart, but " + name +
                         " takes the short way between the two orientations: " +
                         (taken < 1e-7 ? std::string("it does not turn at all") : "a turn of " + frameText(std::round(taken * 1e6) / 1e6) + " degrees") +
                         "; interpolation: euler turns the angles as written");
    }
  }
}

}  // namespace

namespace {

/// Frames that miss every key: each animated track holds its first or last key
/// throughout, so nothing moves (keys written for frames 1-48, frames: 100-200).
std::optional<std::string> missedKeys(const SceneDesc& scene, const std::vector<int>& frames) {
  const auto range = std::minmax_element(frames.begin(), frames.end());
  const double lo = *range.first, hi = *range.second;
  bool animated = false, moves = false;
  double keysFrom = 0, keysTo = 0;
  auto track = [&](const auto& keys) {
    double first = 0, last = 0;
    if (!keySpan(keys, scene.fps, first, last)) return;
    keysFrom = animated ? std::min(keysFrom, first) : first;
    keysTo = animated ? std::max(keysTo, last) : last;
    animated = true;
    moves |= !(hi < first || lo > last);  // (a frame at a key or between keys sees the track)
  };
  forEachCameraKeys(scene.camera, track);
  for (const ObjectDesc& o : scene.objects) forEachObjectKeys(o, track);
  if (!animated || moves) return std::nullopt;
  return "frames " + frameText(lo) + "-" + frameText(hi) + " miss every key (the keys span frames " + frameText(keysFrom) + "-" +
         frameText(keysTo) + "): every track holds its first or last key, so nothing moves";
}

/// An up along the view from the first frame on: no roll before it to carry, so the
/// fallback's (a 60° roll for up [6, -8, 3] seen along itself).
std::optional<std::string> upAlongTheView(const SceneDesc& scene, const std::vector<int>& frames) {
  if (scene.camera.useOrientation) return std::nullopt;
  const CameraDesc* camera = &scene.camera;
  CameraDesc built;
  if (!cameraRollBuilt(*camera, scene.fps)) {
    built = *camera;
    buildCameraRoll(built, scene.fps);
    camera = &built;
  }
  const CameraRoll& roll = camera->roll;
  if (roll.fallbackPoints == 0) return std::nullopt;
  const bool always = roll.fallbackPoints >= roll.points;
  const double until = roll.t0 + static_cast<double>(roll.fallbackPoints - 1) * roll.step;
  std::vector<int> along;
  for (int f : frames)
    if (always || scene.timeOfFrame(f) <= until + 1e-9) along.push_back(f);
  if (along.empty()) return std::nullopt;
  const auto span = std::minmax_element(along.begin(), along.end());
  const std::string which = along.size() == 1 ? "frame " + std::to_string(*span.first)
                                              : "frames " + std::to_string(*span.first) + "-" + std::to_string(*span.second);
  return scene.camera.loc.str() + ": camera up lies along the view (position to look_at) at " + which +
         ": the roll there is the fallback's, right = view x y (view x x within 26 degrees of +-y); give an up across the view";
}

}  // namespace

std::vector<std::string> runWarnings(const SceneDesc& scene, const std::vector<ImageFormat>& formats, const std::vector<int>& frames) {
  std::vector<std::string> warnings = scene.warnings;
  if (scene.camera.useOrientation) longTurns(scene.camera.orientation, "camera orientation", scene.fps, warnings);
  for (const ObjectDesc& o : scene.objects) longTurns(o.rotation, "object '" + o.name + "' rotation", scene.fps, warnings);
  if (scene.render.passes.any() && std::find(formats.begin(), formats.end(), ImageFormat::Exr) == formats.end())
    warnings.push_back("render passes are written to EXR only, and this run writes PNG only: they are not written");
  if (scene.render.cryptomatte.any() && std::find(formats.begin(), formats.end(), ImageFormat::Exr) == formats.end())
    warnings.push_back("render cryptomatte is written to EXR only, and this run writes PNG only: it is not written");
  const RenderSettings& rs = scene.render;
  const bool exr = std::find(formats.begin(), formats.end(), ImageFormat::Exr) != formats.end();
  if (exr && rs.exrPixelType == ExrPixelType::Half) {
    // What a camera ray can meet directly beyond half's largest value: it would be +inf.
    const std::string why = ": a half channel holds at most 65504, so where it is seen directly the EXR's colour is +inf "
                            "(render.exr.pixel_type: float keeps it)";
    auto peak = [](const glm::dvec3& c) { return std::max(c.x, std::max(c.y, c.z)); };
    for (const MaterialDesc& m : scene.materials)
      if (peak(m.emission()) > kHalfMax) warnings.push_back(m.loc.str() + ": material '" + m.name + "' emits up to " + std::to_string(peak(m.emission())) + why);
    if (!scene.environment.enabled && std::max(peak(scene.background.top), peak(scene.background.bottom)) > kHalfMax)
      warnings.push_back("background: the sky reaches " + std::to_string(std::max(peak(scene.background.top), peak(scene.background.bottom))) + why);
  }
  if (rs.exrParts == ExrParts::Single && !exrLossless(rs.exrCompression) && (rs.passes.any() || rs.cryptomatte.any()) &&
      std::find(formats.begin(), formats.end(), ImageFormat::Exr) != formats.end())
    // What each lossy compression does to the data channels (float: Z, id, Cryptomatte...;
    // half: the colour-like passes when pixel_type is half).
    warnings.push_back("render exr parts: single with compression " + rs.exrCompression + ": " +
                       (rs.exrCompression == "pxr24" ? "float channels keep 24 of their 32 bits, so depths and ids change and Cryptomatte's ids no longer match its manifest"
                        : rs.exrCompression.rfind("b44", 0) == 0
                            ? "the passes written in half are compressed lossily too (Z, id and Cryptomatte, in float, stay exact)"
                            : "the passes and Cryptomatte are compressed lossily too (depths, normals and Cryptomatte's ids change)") +
                       "; parts: multi (the default for a lossy compression) keeps them lossless in a ZIP part of their own");
  for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
    if (scene.render.cryptomatte.has(k)) {
      for (const auto& [a, b] : cryptomatteCollisions(scene, k))
        warnings.push_back(std::string("render cryptomatte: in ") + std::string(cryptomatteLayerName(k)) + " '" + a + "' and '" + b +
                           "' hash to one id (" + cryptomatteHex(cryptomatteId(a)) + "): their mattes are one; rename one of them");
      for (const std::string& name : cryptomatteSharedNames(scene, k))
        warnings.push_back(std::string("render cryptomatte: in ") + std::string(cryptomatteLayerName(k)) + " '" + name + "' is " +
                           (k == CryptomatteKind::Object ? "an object's name and the ground plane's" : "a material's name and the default material's (objects that name none)") +
                           ": their mattes are one; rename the " + (k == CryptomatteKind::Object ? "object" : "material"));
    }
  if (frames.empty()) return warnings;
  if (auto w = upAlongTheView(scene, frames)) warnings.push_back(*w);
  if (auto w = missedKeys(scene, frames)) warnings.push_back(*w);
  return warnings;
}

}  // namespace spindle
