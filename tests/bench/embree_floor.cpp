// The Embree-only floor for a scene: render a frame once keeping every ray packet it
// cast, time a full render of it, then time casting exactly those packets again through
// Embree alone (same threads, same query paths, nothing else).
//
//   spindle_embree_floor SCENE [FIRST LAST] [THREADS] [SHADING_ISA]
// prints one line per frame: frame, render seconds, Embree-only seconds, rays.
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "spindle/trace/renderer.h"
#include "spindle/scene/scene_loader.h"
#include "trace/ray_capture.h"  // internal: the bench-only capture of a frame's packets

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENE [FIRST LAST] [THREADS] [SHADING_ISA]\n", argv[0]);
    return 2;
  }
  // As `spindle` does (renderer/cli/main.cpp): freed frame buffers stay in the heap, so
  // that a frame's time does not include the page faults of fresh ones.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  try {
    const spindle::SceneDesc scene = spindle::loadSceneFile(argv[1]);
    const int first = argc > 3 ? std::atoi(argv[2]) : scene.frames.frames.front();
    const int last = argc > 3 ? std::atoi(argv[3]) : scene.frames.frames.back();
    spindle::RenderOptions options;
    options.threads = argc > 4 ? std::atoi(argv[4]) : 0;
    if (argc > 5) options.shadingIsa = argv[5];
    spindle::Renderer renderer(scene, options);
    std::printf("# frame render_s embree_only_s rays (shading kernels: %s)\n", renderer.shadingIsa().c_str());
    for (int f = first; f <= last; ++f) {
      // Each timed pass follows a full pass over the same frame (the capture, then the
      // timed render), so that neither starts with caches the other warmed.
      const auto log = captureRays(renderer, f);
      spindle::FrameStats stats;
      renderer.render(f, &stats);
      std::uint64_t rays = 0;
      const double floor = replayRays(renderer, f, *log, &rays);
      std::printf("%d %.6f %.6f %llu\n", f, stats.seconds, floor, static_cast<unsigned long long>(rays));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
