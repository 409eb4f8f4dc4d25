#pragma once
/// The passes a frame can carry besides its colour (render.passes), as one table. Every
/// place that names passes reads it: the loader (the keys), the framebuffer (a plane per
/// pass), the film (how a pixel's samples combine), the EXR writer (channels and pixel
/// types) and the docs (tests/passes_test.cpp holds scenes/README.md to it). Adding a pass
/// is a row here and its producer in the film (renderer/trace/film.h).
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

namespace spindle {

enum class Pass : std::uint8_t { Depth, Normal, Albedo, Id, Motion, Samples, Vectors, Variance };
inline constexpr int kPassCount = 8;

/// How a pixel's camera samples make its value.
enum class PassRule : std::uint8_t {
  Mean,     ///< the mean over the samples the pixel took (a sample that hits nothing adds 0)
  Nearest,  ///< the value at the nearest surface any sample hit (by camera depth)
  Count,    ///< the number of samples the pixel took
  /// the variance of the pixel's mean colour, from its samples' spread: Σ(x − x̄)² /
  /// (n(n − 1)) per channel; +inf for a pixel of one sample (no spread to measure)
  Variance,
};

/// A channel's pixel type in EXR: the colour's (render.exr.pixel_type) or always 32-bit.
enum class PassPixelType : std::uint8_t { Colour, Float };

struct PassInfo {
  Pass pass;
  std::string_view key;                      ///< its name in render.passes
  int components;                            ///< floats per pixel (1 to 4)
  std::array<std::string_view, 4> channels;  ///< the EXR channel of each component
  PassPixelType pixelType;
  PassRule rule;
  float none;                                ///< the value where no sample hit a surface
  bool data;                                 ///< values, not light: a lossy compression would break them
  std::string_view meaning;                  ///< for the docs
};

inline constexpr float kNoDepth = std::numeric_limits<float>::infinity();

inline constexpr std::array<PassInfo, kPassCount> kPasses = {{
    {Pass::Depth, "depth", 1, {"Z"}, PassPixelType::Float, PassRule::Nearest, kNoDepth, true,
     "camera-space depth of the nearest hit, +inf where no surface is"},
    {Pass::Normal, "normal", 3, {"N.x", "N.y", "N.z"}, PassPixelType::Colour, PassRule::Mean, 0, true,
     "mean world-space shading normal of the hits"},
    {Pass::Albedo, "albedo", 3, {"albedo.R", "albedo.G", "albedo.B"}, PassPixelType::Colour, PassRule::Mean, 0, true,
     "mean base albedo of the hits: base_weight times base_color, on metal and glass too (0 for the sky)"},
    {Pass::Id, "id", 1, {"id"}, PassPixelType::Float, PassRule::Nearest, 0, true,
     "object index + 1 of the nearest hit; 0 for the ground and the sky"},
    {Pass::Motion, "motion", 2, {"motion.u", "motion.v"}, PassPixelType::Float, PassRule::Nearest, 0, true,
     "screen-space motion of the nearest hit's surface point to the next frame, in pixels, +u right, +v up"},
    {Pass::Samples, "samples", 1, {"samples"}, PassPixelType::Float, PassRule::Count, 0, true,
     "the camera samples the pixel took"},
    {Pass::Vectors, "vectors", 4, {"forward.u", "forward.v", "backward.u", "backward.v"}, PassPixelType::Float, PassRule::Nearest, 0, true,
     "Nuke's motion layer: screen-space motion of the nearest hit's surface point to the next frame (forward) and to the previous one (backward), in pixels, +u right, +v up"},
    {Pass::Variance, "variance", 3, {"variance.R", "variance.G", "variance.B"}, PassPixelType::Float, PassRule::Variance, 0, true,
     "the variance of the pixel's mean colour (R, G, B) estimated from its own samples: what `spindle diff --ztest` weighs a difference against"},
}};

constexpr const PassInfo& passInfo(Pass p) { return kPasses[static_cast<size_t>(p)]; }

/// The pass whose render.passes key is `key`, if any.
constexpr std::optional<Pass> passByKey(std::string_view key) {
  for (const PassInfo& info : kPasses)
    if (info.key == key) return info.pass;
  return std::nullopt;
}

/// The passes a scene asks for. (Always inlined: the kernels, compiled once per
/// instruction set, call them, and an out-of-line copy emitted by a wide build could be
/// the one the linker keeps for every caller: tests/kernel_symbols.sh.)
class PassSet {
 public:
  [[gnu::always_inline]] constexpr bool has(Pass p) const { return (bits_ >> static_cast<unsigned>(p)) & 1u; }
  [[gnu::always_inline]] constexpr void add(Pass p) { bits_ |= 1u << static_cast<unsigned>(p); }
  [[gnu::always_inline]] constexpr bool any() const { return bits_ != 0; }
  /// Any pass whose values come from the surfaces the camera hit (Mean and Nearest ones).
  [[gnu::always_inline]] constexpr bool anyOfSurfaces() const {
    for (const PassInfo& info : kPasses)
      if (has(info.pass) && (info.rule == PassRule::Mean || info.rule == PassRule::Nearest)) return true;
    return false;
  }
  constexpr bool operator==(const PassSet&) const = default;

 private:
  std::uint32_t bits_ = 0;
};

}  // namespace spindle
