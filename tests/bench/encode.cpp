// The cost of writing a frame: renders one frame of a scene, then writes it again and
// again in each format, timing the encode alone on one thread (writeImage), the whole
// atomic write (temporary, fsync, rename), and the encode on every CPU, medians of the
// repeats.
//
//   spindle_encode SCENE [FRAME] [REPEATS]
// prints one line per format: format, encode ms, atomic write ms, parallel encode ms, bytes.
#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "spindle/support/atomic_file.h"
#include "spindle/image/image_io.h"
#include "spindle/trace/renderer.h"
#include "spindle/scene/scene_loader.h"

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

double millisecondsOf(const auto& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENE [FRAME] [REPEATS]\n", argv[0]);
    return 2;
  }
  // As `spindle` does (renderer/cli/main.cpp): freed buffers stay in the heap.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  try {
    const spindle::SceneDesc scene = spindle::loadSceneFile(argv[1]);
    const int frame = argc > 2 ? std::atoi(argv[2]) : scene.frames.frames.front();
    const int repeats = argc > 3 ? std::atoi(argv[3]) : 9;
    spindle::Renderer renderer(scene, {});
    const spindle::Framebuffer fb = renderer.render(frame);
    const spindle::FrameMetadata meta{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, scene.contentHash};
    char tmpl[] = "/tmp/spindle-encode-XXXXXX";
    const std::filesystem::path dir = mkdtemp(tmpl);
    std::printf("# format encode_ms atomic_write_ms encode_ms_%d_threads bytes (%dx%d, frame %d)\n", renderer.threads(), fb.width,
                fb.height, frame);
    for (const spindle::ImageFormat format : {spindle::ImageFormat::Exr, spindle::ImageFormat::Png}) {
      const std::string path = (dir / (format == spindle::ImageFormat::Exr ? "f.exr" : "f.png")).string();
      std::vector<double> encode, atomic, parallel;
      for (int r = 0; r < repeats; ++r) {
        encode.push_back(millisecondsOf([&] { spindle::writeImage(path, format, fb, scene.render, meta, 1); }));
        atomic.push_back(millisecondsOf([&] {
          spindle::writeAtomically(path, [&](const std::string& tmp) { spindle::writeImage(tmp, format, fb, scene.render, meta, 1); });
        }));
        parallel.push_back(millisecondsOf([&] { spindle::writeImage(path, format, fb, scene.render, meta, renderer.threads()); }));
      }
      std::printf("%s %.3f %.3f %.3f %lld\n", format == spindle::ImageFormat::Exr ? "exr" : "png", median(encode), median(atomic),
                  median(parallel), static_cast<long long>(std::filesystem::file_size(path)));
    }
    std::filesystem::remove_all(dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
