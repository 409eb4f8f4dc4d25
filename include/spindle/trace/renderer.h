#pragma once
/// Renders frames of a scene: geometry and Embree scenes are built once when the
/// Renderer is made; each render() evaluates the frame, sets the instance transforms,
/// and traces 4x4 pixel blocks of 16-wide ray packets in parallel tiles.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "spindle/image/framebuffer.h"
#include "spindle/image/row_progress.h"
#include "spindle/scene/scene.h"

namespace spindle {

struct RenderOptions {
  int threads = 0;         ///< 0 = every CPU this process may use
  int tileSize = 16;       ///< pixels; a multiple of 4
  /// Embree's device configuration. The ISA is pinned so that every machine that has
  /// it traces the same bits (README.md, "Reproducible frames").
  std::string embreeConfig = "isa=avx2";
  /// The build of Spindle's own kernels (ray generation, hit decoding, shading):
  /// "auto" for the widest this CPU runs, or one of supportedShadingIsas(). Every build
  /// gives the same bits; the choice is one of speed (and of tests that prove it).
  std::string shadingIsa = "auto";
};

struct FrameStats {
  double seconds = 0;
  std::uint64_t cameraRays = 0, shadowRays = 0, secondaryRays = 0;
  std::uint64_t rays() const { return cameraRays + shadowRays + secondaryRays; }
};

/// What a scene's images cost the process, once: its textures (OpenImageIO loaded, the
/// files read, their mip pyramids made; the pyramids' bytes in memory) and its
/// environment map (read, and its distribution built).
struct AssetStats {
  int textures = 0;
  double textureSeconds = 0;
  std::uint64_t textureBytes = 0;
  bool environment = false;
  int environmentWidth = 0, environmentHeight = 0;
  double environmentSeconds = 0;
};

/// Thrown by render() when `cancel` was set while it ran.
struct RenderCancelled {};

class Renderer {
 public:
  Renderer(const SceneDesc& scene, const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders `frame`: a pure function of the scene and the frame number. Throws
  /// ResourceError (outOfMemoryMessage) when the frame's buffers cannot be allocated.
  Framebuffer render(int frame, FrameStats* stats = nullptr, const std::atomic<bool>* cancel = nullptr);

  /// The zeroed buffers of one frame: RGBA and the passes the scene asks for. Throws
  /// ResourceError (outOfMemoryMessage) when they cannot be allocated.
  Framebuffer newFramebuffer() const;
  /// render(), into `fb` (from newFramebuffer()), telling `rows` (if given) as rows
  /// become final, top to bottom, so that a writer can encode them meanwhile. When it
  /// throws (RenderCancelled, RenderError), `rows` is abandoned.
  void renderInto(int frame, Framebuffer& fb, FrameStats* stats, const std::atomic<bool>* cancel, RowProgress* rows);

  double buildSeconds() const;    ///< meshes and bottom-level Embree scenes
  int threads() const;            ///< the concurrency actually used
  const std::string& shadingIsa() const;  ///< the kernel build in use ("avx512", ...)
  AssetStats assetStats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend struct RendererInternals;  // the library's own tools (renderer/trace/ray_capture.h)
};

/// Throws UsageError, naming the flag, for options the Renderer would refuse or that
/// would be silently ignored: a tile size that is not a multiple of 4 in [4, 1024], an
/// Embree configuration key Embree does not know (it ignores those without a word), a
/// shading ISA this CPU or build lacks.
void checkRenderOptions(const RenderOptions& options);

/// The bytes of one frame's buffers (RGBA and the passes the settings ask for, as float).
std::uint64_t framebufferBytes(const RenderSettings& settings);
/// What a run of `scene` needs at its peak, estimated before anything is built: two
/// frames' buffers (one renders while the one before is written) and the encoder's
/// half of one, every shape's mesh with Embree's BVH over it (kBytesPerTriangle), and
/// the process itself. Measured against Slurm-style limits on this build: within ~10%.
struct MemoryEstimate {
  std::uint64_t buffers = 0;   ///< one frame's (framebufferBytes)
  std::uint64_t meshes = 0;    ///< meshes and BVHs
  /// The textures' mip pyramids and the environment map's tables (for the images whose
  /// size readImageSize reads), and what loading OpenImageIO for them costs.
  std::uint64_t images = 0;
  std::uint64_t resident = 0;  ///< the peak resident size of the whole process (a cgroup's, Slurm --mem's measure)
  /// What the run adds, at the least, to the address space it maps now (ulimit -v's
  /// measure): one frame, the meshes, and Embree's device and the threads' stacks.
  std::uint64_t addressSpace = 0;
};
/// `frames`: those the run renders (an animated texture's files are sized over them,
/// the largest of each; none given: the scene's frame range).
MemoryEstimate estimateMemory(const SceneDesc& scene, const std::vector<int>& frames = {});

/// Throws ResourcesTooSmall (exit 78) when a memory limit is in force (memoryLimit) and
/// `need` does not fit what it leaves (a cgroup: the resident peak; ulimit -v: the address
/// space of one frame at a time): the message gives the need, the limit and what to ask for.
void checkMemoryFits(const MemoryEstimate& need);

/// Why a frame could not be allocated, with its resolution and the memory it needs.
std::string outOfMemoryMessage(const RenderSettings& settings);
/// The kernel builds (RenderOptions::shadingIsa) that this binary has and this CPU
/// runs, narrowest first: "baseline", then "avx2" (x86-64-v3), "avx512" (x86-64-v4).
std::vector<std::string> supportedShadingIsas();

}  // namespace spindle
