// libFuzzer target: a scene file's bytes through everything that reads it before Embree
// does: the YAML reader and scene loader, validate's checks, the animation of every
// object and the camera at a few frames and over a shutter, and the mesher of every
// shape. A scene error is a correct answer; a crash, a sanitizer report, a leak or an
// exception of another kind is a bug. Built only with clang (-DSPINDLE_FUZZ=ON); run by ctest for about a minute
// over tests/fuzz/corpus/, or by hand:
//   build/clang-sanitize/tests/spindle_scene_fuzz -max_total_time=600 /tmp/corpus tests/fuzz/corpus
#include <cstddef>
#include <cstdint>
#include <string>

#include "spindle/animation/animation.h"
#include "spindle/animation/motion.h"
#include "spindle/error.h"
#include "spindle/geometry/mesh.h"
#include "spindle/scene/profile.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/scene/scene_loader.h"

namespace {

void exercise(const std::string& text) {
  using namespace spindle;
  SceneDesc scene;
  try {
    scene = loadSceneFromString(text, "fuzz.yaml");
  } catch (const SceneError&) {
    return;  // told at a file:line:col: what the loader is for
  } catch (const UsageError&) {
    return;
  }
  buildCameraRoll(scene.camera, scene.fps);  // as the commands do after loading
  try {
    checkRenderable(scene);
  } catch (const SceneError&) {
  } catch (const UsageError&) {
  } catch (const ModuleError&) {  // a format whose module is not beside the fuzzer
  }
  // The first, middle and last frames, and one between frames.
  const auto& frames = scene.frames.frames;
  if (!frames.empty()) {
    for (double f : {double(frames.front()), double(frames[frames.size() / 2]), double(frames.back()), frames.front() + 0.5}) {
      const FrameState state = evaluate(scene, f);
      (void)frameProblem(scene, state);
    }
    // Motion blur: the time steps of every object (up to 16) and the camera over the
    // first frame's shutter.
    if (const auto& blur = scene.render.motionBlur) {
      const double open = blur->openAt(frames.front()), close = blur->closeAt(frames.front());
      (void)cameraMotion(scene, open, close);
      for (size_t i = 0; i < scene.objects.size() && i < 16; ++i) (void)objectMotion(scene, i, open, close);
    }
  }
  for (const ShapeDesc& shape : scene.shapes) {
    if (sweepSegments(shape) > 4096) continue;  // a legal but slow mesh: not what is fuzzed here
    (void)buildRevolvedMesh(shape);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  exercise(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
