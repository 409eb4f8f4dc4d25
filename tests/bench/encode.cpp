// The cost of writing a frame: renders one frame of a scene, then writes it again and
// again in each format, one core, timing the encode alone (writeImage) and the whole
// atomic write (temporary, fsync, rename), medians of the repeats.
//
//   spindle_encode SCENE [FRAME] [REPEATS]
// prints one line per format: format, encode ms, atomic write ms, bytes.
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

#include "spindle/atomic_file.h"
#include "spindle/image_io.h"
#include "spindle/renderer.h"
#include "spindle/scene_loader.h"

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
  try {
    const spindle::SceneDesc scene = spindle::loadSceneFile(argv[1]);
    const int frame = argc > 2 ? std::atoi(argv[2]) : scene.frames.frames.front();
    const int repeats = argc > 3 ? std::atoi(argv[3]) : 9;
    spindle::Renderer renderer(scene, {});
    const spindle::Framebuffer fb = renderer.render(frame);
    const spindle::FrameMetadata meta{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, scene.contentHash};
    char tmpl[] = "/tmp/spindle-encode-XXXXXX";
    const std::filesystem::path dir = mkdtemp(tmpl);
    std::printf("# format encode_ms atomic_write_ms bytes (%dx%d, frame %d)\n", fb.width, fb.height, frame);
    for (const spindle::ImageFormat format : {spindle::ImageFormat::Exr, spindle::ImageFormat::Png}) {
      const std::string path = (dir / (format == spindle::ImageFormat::Exr ? "f.exr" : "f.png")).string();
      std::vector<double> encode, atomic;
      for (int r = 0; r < repeats; ++r) {
        encode.push_back(millisecondsOf([&] { spindle::writeImage(path, format, fb, scene.render, meta); }));
        atomic.push_back(millisecondsOf([&] {
          spindle::writeAtomically(path, [&](const std::string& tmp) { spindle::writeImage(tmp, format, fb, scene.render, meta); });
        }));
      }
      std::printf("%s %.3f %.3f %lld\n", format == spindle::ImageFormat::Exr ? "exr" : "png", median(encode), median(atomic),
                  static_cast<long long>(std::filesystem::file_size(path)));
    }
    std::filesystem::remove_all(dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  return 0;
}
