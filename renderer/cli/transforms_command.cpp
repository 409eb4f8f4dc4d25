// `spindle transforms` and `spindle validate`: the animation core, without rendering.
#include <cstdio>
#include <iostream>

#include "cli/commands.h"
#include "support/json.h"
#include "spindle/animation/animation.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/scene/path_map.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/sequence/output_path.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/scene/scene_loader.h"

namespace spindle::cli {

void printError(const std::string& message) {
  std::fflush(stdout);
  std::fprintf(stderr, "ERROR: %s\n", message.c_str());
  std::fflush(stderr);
}

SceneDesc loadMappedScene(const std::string& scenePath, const std::string& pathMap, std::string* pattern, const LoadLimits& limits) {
  SceneDesc scene;
  if (pathMap.empty()) {
    scene = loadSceneFile(scenePath, limits);
  } else {
    const PathMap map = PathMap::fromFile(pathMap);
    scene = loadSceneFile(map.map(scenePath), limits);
    map.mapScenePaths(scene);
    if (pattern && !pattern->empty()) *pattern = map.map(*pattern);
  }
  buildCameraRoll(scene.camera, scene.fps);  // once: every command evaluates frames
  hashSceneAssets(scene);  // (after the mapping: the files it reads are the mapped ones)
  return scene;
}

int runValidate(const std::string& scenePath, const std::string& pathMap, std::uint64_t maxTriangles) {
  SceneDesc scene = loadMappedScene(scenePath, pathMap, nullptr, LoadLimits{maxTriangles});
  checkColorSettings(scene);  // (first: its errors are at their keys, exit 2)
  checkRenderable(scene);
  std::vector<std::string> warnings = checkSceneImages(scene, scene.frames.frames);
  // The warnings render prints for the scene's own output and frames.
  for (const std::string& w : runWarnings(scene, outputFormats(scene.output, ""), scene.frames.frames)) warnings.push_back(w);
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("%s: ok (%zu objects, %zu shapes, %zu lights%s, frames %s)\n", scenePath.c_str(), scene.objects.size(), scene.shapes.size(),
              scene.lights.size(), scene.environment.enabled ? ", an environment map" : "", scene.frames.spec.c_str());
  return kExitOk;
}

int runTransforms(const TransformsArgs& args) {
  const SceneDesc scene = loadMappedScene(args.scene, args.pathMap, nullptr, LoadLimits{args.maxTriangles});
  // Fractional frames too: a track between frames (what a shutter sees).
  const std::vector<double> frames =
      args.frames ? parseFractionalFrameSpec(*args.frames) : std::vector<double>(scene.frames.frames.begin(), scene.frames.frames.end());
  std::string out;
  for (double frame : frames) {
    const FrameState state = evaluate(scene, frame);
    const std::string head = "{\"frame\": " + json::number(frame) + ", \"time\": " + json::number(state.time);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const ObjectState& o = state.objects[i];
      const double q[4] = {o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z};
      double m[16];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c * 4 + r] = o.worldFromObject[c][r];
      out += head + ", \"object\": " + json::string(scene.objects[i].name) + ", \"rotation\": " + json::array(q, 4) +
             ", \"translation\": " + json::vec3(o.translation) + ", \"scale\": " + json::vec3(o.scale) +
             ", \"world_from_object\": " + json::array(m, 16) + ", \"visible\": " + (isVisible(o) ? "true" : "false") + "}\n";
    }
    const CameraState& c = state.camera;
    out += head + ", \"camera\": {\"position\": " + json::vec3(c.position) + ", \"forward\": " + json::vec3(c.forward) +
           ", \"up\": " + json::vec3(c.up) + ", \"right\": " + json::vec3(c.right) +
           ", \"fov\": " + json::number(c.fovDegrees) + ", \"aperture_radius\": " + json::number(c.apertureRadius) +
           ", \"focus_distance\": " + json::number(c.focusDistance) + "}}\n";
    if (out.size() > (1u << 16)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return std::fflush(stdout) == 0 ? kExitOk : kExitFrameFailed;
}

}  // namespace spindle::cli
