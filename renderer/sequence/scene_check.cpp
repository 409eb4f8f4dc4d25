#include "spindle/sequence/scene_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "spindle/animation/animation.h"
#include "spindle/error.h"
#include "spindle/image/image_io.h"
#include "spindle/sequence/output_path.h"

namespace spindle {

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

  // Every frame of the range (evenly sampled beyond kMaxCheckedFrames), and the frames of
  // every key inside the range: a spike at one key is caught however the range is sampled.
  const std::vector<int>& frames = scene.frames.frames;
  std::vector<double> check;
  const size_t n = frames.size(), sampled = std::min(n, kMaxCheckedFrames);
  for (size_t k = 0; k < sampled; ++k) check.push_back(frames[sampled < 2 ? 0 : k * (n - 1) / (sampled - 1)]);
  const auto range = std::minmax_element(frames.begin(), frames.end());
  // With motion blur, a frame sees the scene over its whole shutter: its ends too.
  const auto& blur = scene.render.motionBlur;
  const double lo = blur ? blur->openAt(*range.first) : *range.first, hi = blur ? blur->closeAt(*range.second) : *range.second;
  if (blur)
    for (size_t k = 0, m = check.size(); k < m; ++k) check.push_back(blur->openAt(check[k])), check.push_back(blur->closeAt(check[k]));
  auto keyFrames = [&](const auto& keys) {
    for (const auto& key : keys) {
      const double f = key.time * scene.fps + 1;
      if (f >= lo && f <= hi) check.push_back(f);
    }
  };
  // Where a Catmull-Rom track overshoots its keys the most (between keys), when a
  // frame's shutter is open then; the frames are looked up only with motion blur.
  const std::set<int> rendered = blur ? std::set<int>(frames.begin(), frames.end()) : std::set<int>();
  // Between two turning points the track is monotone, so the most a shutter sees of it
  // is at the turning point, if a shutter holds it, else at the shutter end nearest it:
  // the last to close before it and the first to open after it.
  auto extremes = [&](const VectorTrack& track) {
    if (!blur) return;
    const double before = blur->openAt(0), S = blur->shutter;  // frame g's shutter: [g + before, g + before + S]
    for (double t : vectorTrackExtremes(track)) {
      const double f = t * scene.fps + 1;
      bool seen = false;
      for (double g = std::ceil(f - before - S); g <= f - before && !seen; ++g) seen = rendered.count(static_cast<int>(g)) > 0;
      if (seen) check.push_back(f);
      if (auto it = rendered.upper_bound(static_cast<int>(std::floor(f - before - S))); it != rendered.begin())
        check.push_back(blur->closeAt(*std::prev(it)));
      if (auto it = rendered.lower_bound(static_cast<int>(std::ceil(f - before))); it != rendered.end())
        check.push_back(blur->openAt(*it));
    }
  };
  extremes(scene.camera.position);
  extremes(scene.camera.lookAt);
  for (const ObjectDesc& o : scene.objects) extremes(o.translation), extremes(o.scale);
  keyFrames(scene.camera.position.keys);
  keyFrames(scene.camera.lookAt.keys);
  keyFrames(scene.camera.orientation.keys);
  keyFrames(scene.camera.up.keys);
  keyFrames(scene.camera.fov.track.keys);
  keyFrames(scene.camera.apertureRadius.track.keys);
  if (scene.camera.focusDistance) keyFrames(scene.camera.focusDistance->track.keys);
  for (const ObjectDesc& o : scene.objects) {
    keyFrames(o.rotation.keys);
    keyFrames(o.translation.keys);
    keyFrames(o.scale.keys);
  }
  // Up to kMaxCheckedFrames evaluations: with the camera's roll built once.
  SceneDesc rolled;
  const SceneDesc* evaluated = &scene;
  if (!cameraRollBuilt(scene.camera, scene.fps)) {
    rolled = scene;
    buildCameraRoll(rolled.camera, rolled.fps);
    evaluated = &rolled;
  }
  for (double f : check)
    if (const auto problem = frameProblem(*evaluated, evaluate(*evaluated, f))) {
      char name[32];
      std::snprintf(name, sizeof name, "%.10g", f);
      throw SceneError(problem->loc, std::string("frame ") + name + ": " + problem->message);
    }
}

}  // namespace spindle
