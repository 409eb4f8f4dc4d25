#include "sequence/frame_metadata.h"

#include <cmath>

#include "spindle/animation/animation.h"
#include "spindle/animation/camera_projection.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/support/constants.h"

namespace spindle {

FrameMetadata frameStamp(const SceneDesc& scene, int frame) {
  // (An animated texture's file of this frame is this frame's own input.)
  return FrameMetadata{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, frameContentHash(scene, frame)};
}

FrameMetadata frameMetadata(const SceneDesc& scene, int frame) {
  FrameMetadata meta = frameStamp(scene, frame);
  const CameraState camera = evaluateCamera(scene.camera, scene.timeOfFrame(frame), scene.fps);
  const CameraProjection p = cameraProjection(camera, static_cast<double>(scene.render.width) / scene.render.height);
  meta.hasCamera = true;
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = 0; j < 4; ++j) {
      meta.worldToCamera[i * 4 + j] = static_cast<float>(p.worldToCamera[i][j]);
      meta.worldToNDC[i * 4 + j] = static_cast<float>(p.worldToNDC[i][j]);
    }
  const auto& blur = scene.render.motionBlur;
  meta.shutterOpen = static_cast<float>(blur ? blur->openAt(frame) : frame);
  meta.shutterClose = static_cast<float>(blur ? blur->closeAt(frame) : frame);
  meta.fps = scene.fps;
  // The lens as a 36 mm-wide filmback (Blender's default sensor, fitted to the width)
  // would have it: the focal length that gives this vertical fov, and the f-stop of the
  // aperture's diameter with a scene unit read as a metre.
  const double aspect = static_cast<double>(scene.render.width) / scene.render.height;
  const double filmWidth = 36, filmHeight = filmWidth / aspect;
  const double focal = filmHeight / 2 / std::tan(camera.fovDegrees * kPi / 360);
  meta.hasLens = true;
  meta.focus = static_cast<float>(camera.focusDistance);
  meta.hasAperture = camera.apertureRadius > 0;
  meta.fStop = meta.hasAperture ? static_cast<float>(focal / (2 * camera.apertureRadius * 1000)) : 0.0f;
  meta.focalLength = static_cast<float>(focal);
  meta.filmback = {static_cast<float>(filmWidth), static_cast<float>(filmHeight)};
  meta.userAttributes = scene.render.exrAttributes;
  meta.workingSpace = scene.render.color.workingSpace;
  for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
    if (scene.render.cryptomatte.has(k)) {
      const std::string name(cryptomatteLayerName(k));
      meta.cryptomatte.push_back({name, cryptomatteKey(name), cryptomatteManifest(scene, k)});
    }
  return meta;
}

}  // namespace spindle
