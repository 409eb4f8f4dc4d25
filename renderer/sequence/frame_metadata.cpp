#include "sequence/frame_metadata.h"

#include "spindle/animation/animation.h"
#include "spindle/animation/camera_projection.h"

namespace spindle {

FrameMetadata frameStamp(const SceneDesc& scene, int frame) {
  return FrameMetadata{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, scene.contentHash};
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
  for (CryptomatteKind k : {CryptomatteKind::Object, CryptomatteKind::Material})
    if (scene.render.cryptomatte.has(k)) {
      const std::string name(cryptomatteLayerName(k));
      meta.cryptomatte.push_back({name, cryptomatteKey(name), cryptomatteManifest(scene, k)});
    }
  return meta;
}

}  // namespace spindle
