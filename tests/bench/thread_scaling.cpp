// Thread scaling measured side by side: one renderer with one thread and one with every
// CPU, taking turns frame by frame in one process, so that a noisy neighbour slows both
// alike rather than whichever ran second.
//
//   spindle_thread_scaling SCENE FIRST LAST
// prints one line per frame: frame, seconds with 1 thread, seconds with all CPUs.
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "spindle/trace/renderer.h"
#include "spindle/scene/scene_loader.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SCENE FIRST LAST\n", argv[0]);
    return 2;
  }
  // As `spindle` does: freed frame buffers stay in the heap (no page faults per frame).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  try {
    const spindle::SceneDesc scene = spindle::loadSceneFile(argv[1]);
    spindle::RenderOptions one, all;
    one.threads = 1;
    spindle::Renderer single(scene, one), parallel(scene, all);
    std::printf("# frame one_thread_s %d_threads_s\n", parallel.threads());
    for (int f = std::atoi(argv[2]); f <= std::atoi(argv[3]); ++f) {
      spindle::FrameStats a, b;
      single.render(f, &a);
      parallel.render(f, &b);
      std::printf("%d %.6f %.6f\n", f, a.seconds, b.seconds);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
