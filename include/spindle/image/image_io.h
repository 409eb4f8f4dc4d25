#pragma once
/// Frames to files and back: EXR (linear, named channels, metadata) and PNG (sRGB by
/// Spindle's own curve), written by OpenEXR and libpng; any image read back through
/// OpenImageIO, which the first readImage loads (image_module.h).
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spindle/image/framebuffer.h"
#include "spindle/image/row_progress.h"
#include "spindle/scene/scene.h"

namespace spindle {

enum class ImageFormat { Exr, Png };

/// The format an output path's extension names (.exr, .png; any case), if any.
std::optional<ImageFormat> formatForPath(const std::string& path);

/// A Cryptomatte layer's header (EXR): its name (CryptoObject), key (cryptomatteKey)
/// and manifest (JSON).
struct CryptomatteLayerMeta {
  std::string name, key, manifest;
};

/// What goes into a frame's header so that a file tells where it came from.
struct FrameMetadata {
  int frame = 0;
  double time = 0;
  int samples = 0;
  std::uint64_t seed = 0;
  std::uint64_t sceneHash = 0;
  /// EXR only: the camera at the frame's time as OpenEXR's standard `worldToCamera` and
  /// `worldToNDC` (Imath M44f, row-major: m[row * 4 + column]), and `spindle:shutter`,
  /// the frame times (open, close) it integrates ((f, f): an instant).
  bool hasCamera = false;
  std::array<float, 16> worldToCamera{}, worldToNDC{};
  float shutterOpen = 0, shutterClose = 0;
  std::vector<CryptomatteLayerMeta> cryptomatte;  ///< EXR only: the layers the frame's channels hold
  /// EXR only: the scene's frame rate (`framesPerSecond`, as a rational), and the lens at
  /// the frame's time: `focus` (scene units, read as metres) always, `aperture` (the
  /// f-stop) when the lens has one, and `spindle:focalLength`, `spindle:filmback` (mm).
  double fps = 0;  ///< 0: none
  bool hasLens = false, hasAperture = false;
  float focus = 0, fStop = 0, focalLength = 0;
  std::array<float, 2> filmback{};
  std::vector<ExrUserAttribute> userAttributes;  ///< render.exr.attributes, last in the header
  /// When the frame was made, seconds since 1970 (UTC), for the header's date (EXR
  /// capDate in local time with utcOffset, PNG tIME in UTC): 0 gives the fixed date
  /// (identical bytes for identical frames); `--real-date` sets it.
  std::int64_t writtenAt = 0;
  /// EXR only: the working colour space's name (render.color.working_space).
  std::string workingSpace = "lin_rec709_scene";
};

/// Writes `fb` to `path` (the exact name; see atomic_file.h for the rename), encoding on
/// up to `threads` threads where the format allows (EXR ZIP chunks; the bytes are the
/// same for any number). With `rows`, `fb` is still being rendered: rows are encoded as
/// they become final, on this thread, and what is left when the last one is, on
/// `threads`; an abandoned frame throws FrameAbandoned. Throws RenderError when the file
/// cannot be written, and ResourceError when its buffers cannot be allocated.
void writeImage(const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& settings,
                const FrameMetadata& meta, int threads = 1, RowProgress* rows = nullptr);

/// Loads what writing `format` with `settings` needs beyond the executable (the DWA
/// module for dwaa/dwab), so that a missing piece stops a run before anything renders.
/// Throws ModuleError.
void prepareWriter(ImageFormat format, const RenderSettings& settings);

/// render.color with a config: reads it through the image module (OpenImageIO, which
/// wraps OpenColorIO) and checks the working space, display, view and look named, as
/// every PNG will use them; names the working space (the config's scene_linear role)
/// when the scene names none. Throws SceneError at the key at fault (exit 2),
/// ModuleError when OpenImageIO cannot be loaded. Nothing without a config.
void checkColorSettings(SceneDesc& scene);

/// The sRGB transfer curve (IEC 61966-2-1) from linear [0, 1].
float linearToSrgb(float linear);

/// An image read back: every channel as float, interleaved, with its header attributes.
struct ImageData {
  int width = 0, height = 0;
  bool floating = false;  ///< the file stores half or float values (else integers: 8 or 16 bits)
  std::vector<std::string> channels;
  std::vector<float> pixels;
  std::map<std::string, std::string> attributes;
  float at(int x, int y, int c) const {
    return pixels[(static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * channels.size() + static_cast<size_t>(c)];
  }
  int channel(const std::string& name) const {
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i] == name) return static_cast<int>(i);
    return -1;
  }
};

/// A frame file's header, read without decoding its pixels (`spindle check`, and
/// --skip-existing): whether the file is whole and what it says it is.
struct FrameFileHeader {
  /// Empty: whole. Else why not, in a few words: not an EXR (a PNG), a header that does
  /// not read, the chunk table or a chunk cut off (EXR), no IEND (PNG).
  std::string damage;
  int width = 0, height = 0;
  /// The frame attributes found (image/frame_attributes.h), their values as text in the
  /// form the writer gives them.
  std::map<std::string, std::string> attributes;
};

/// The header attributes that make a file this frame (frame, time, samples, seed, scene
/// hash: every `spindle:` attribute but the version), as inspectFrameFile gives them
/// back. A file whose attributes differ was rendered from another scene or settings.
std::map<std::string, std::string> frameIdentity(const FrameMetadata& meta);

/// Inspects `path` as a `format` file: EXR through OpenEXR's header and chunk table,
/// checking that every chunk is present; PNG by walking its chunks to IEND. Never throws
/// for a bad file: `damage` says what is wrong (a file that cannot be opened too).
FrameFileHeader inspectFrameFile(const std::string& path, ImageFormat format);

/// Reads any image OpenImageIO can; throws InputError when it cannot.
ImageData readImage(const std::string& path);

}  // namespace spindle
