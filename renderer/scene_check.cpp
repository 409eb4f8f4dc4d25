#include "spindle/scene_check.h"

#include "spindle/animation.h"
#include "spindle/error.h"
#include "spindle/image_io.h"
#include "spindle/output_path.h"

namespace spindle {

void checkRenderable(const SceneDesc& scene) {
  std::vector<ImageFormat> formats;
  try {
    formats = outputFormats(scene.output, "");
    checkFramesFit(scene.output, scene.frames.frames.size());
  } catch (const UsageError& e) {
    throw SceneError(scene.outputLoc, e.what());
  }
  for (ImageFormat f : formats) prepareWriter(f, scene.render);
  // DWA is an EXR setting: its module is needed whenever EXR frames are written, -o too.
  prepareWriter(ImageFormat::Exr, scene.render);

  const std::vector<int>& frames = scene.frames.frames;
  const size_t n = frames.size(), checked = std::min(n, kMaxCheckedFrames);
  for (size_t k = 0; k < checked; ++k) {
    const size_t i = checked < 2 ? 0 : k * (n - 1) / (checked - 1);
    const FrameState state = evaluate(scene, frames[i]);
    if (const auto problem = frameProblem(scene, state)) {
      const SourceLoc& at = problem->object >= 0 ? scene.objects[static_cast<size_t>(problem->object)].loc : scene.camera.loc;
      throw SceneError(at, "frame " + std::to_string(frames[i]) + ": " + problem->message);
    }
  }
}

}  // namespace spindle
