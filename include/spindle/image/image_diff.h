#pragma once
/// Image comparison with idiff's semantics (OpenImageIO's compare underneath), plus a
/// check that idiff lacks: a NaN or infinity where the other image is finite fails.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spindle/error.h"

namespace spindle {

/// Exit codes of `spindle diff`, the same as idiff's.
/// A comparison's verdict; its value is diff's exit code (error.h).
enum class DiffVerdict : int {
  Pass = kDiffPass,
  Warn = kDiffWarn,
  Fail = kDiffFail,
  Mismatch = kDiffMismatch,
  Unreadable = kDiffUnreadable
};

const char* verdictName(DiffVerdict v);

struct DiffOptions {
  /// A value fails when |a-b| > fail and |a-b| / mean(|a|, |b|) > failRelative.
  double fail = 1e-6, failRelative = 0;
  /// The image fails when more than failPercent of its pixels fail, or any error
  /// exceeds hardFail. Warnings likewise.
  double failPercent = 0, hardFail = std::numeric_limits<double>::infinity();
  double warn = 1e-6, warnRelative = 0, warnPercent = 0, hardWarn = std::numeric_limits<double>::infinity();
  /// idiff's -allowfailures: up to this many pixels may fail by any amount and the
  /// image still passes (they are not counted as warnings either).
  std::uint64_t allowFailures = 0;
  /// NaN or infinity at the same pixel and channel of both images: false, the image
  /// fails (a renderer that writes NaN is broken); true, they match.
  bool nanMatch = false;
  /// idiff's -p: Yee's perceptual test too (OpenImageIO's compare_Yee); the image fails
  /// when more than failPercent of its pixels fail it.
  bool perceptual = false;
  std::vector<std::string> channels;  ///< compare only these (by name); empty = all
  std::string diffImage;              ///< write |A - B| × diffScale here (RGB only, opaque, when compared)
  double diffScale = 1;
  /// For the HTML report: write PREFIX + "a.png", "b.png" (the images as the PNG writer
  /// maps colour), "heat.png" (the colour difference, heatLevel's scale) and, when the
  /// alpha channels differ, "alpha.png" (|ΔA| as grey). Empty: none.
  std::string reportImages;
};

/// The report's heat map: the largest of |ΔR|, |ΔG|, |ΔB| on a log scale, black at 0,
/// then from 1e-4 (dark purple) through 1e-3, 1e-2, 0.1 to 1 and above (white): this
/// returns its position in [0, 1] (0 also for no difference).
inline double heatLevel(double error) {
  if (!(error > 0)) return 0;
  const double t = (std::log10(error) + 4) / 4;
  return t < 0 ? 0 : t > 1 ? 1 : t;
}

struct DiffReport {
  DiffVerdict verdict = DiffVerdict::Pass;
  std::string message;  ///< why, for mismatches and unreadable files
  int width = 0, height = 0;
  std::vector<std::string> channels;
  /// With NaN or infinity in an image, mean, RMS and PSNR are of the values finite in
  /// both (else they would be NaN); maxError is inf where an infinity meets a finite value.
  double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
  double p95Error = 0;  ///< 95th percentile over pixels of the largest channel error
  int maxX = 0, maxY = 0;
  std::string maxChannel;
  std::vector<float> maxValuesA, maxValuesB;  ///< the compared channels at the max-error pixel
  /// Colour (R, G, B) and alpha (A) apart, where the compared channels hold them.
  bool hasColour = false, hasAlpha = false;
  double colourMeanError = 0, colourMaxError = 0, alphaMeanError = 0, alphaMaxError = 0;
  std::uint64_t pixels = 0, warnPixels = 0, failPixels = 0;
  std::uint64_t nonFiniteMismatches = 0;  ///< values NaN/inf in one image only (or another infinity)
  std::uint64_t nonFiniteMatches = 0;     ///< the same NaN/inf at the same pixel and channel of both
  /// Where, in scan order, the first non-finite value is in either image, the first that
  /// meets another value, and the first that meets itself (x = -1: none).
  struct Place {
    int x = -1, y = -1;
    std::string channel;
    bool found() const { return x >= 0; }
  };
  Place firstNonFinite, firstNonFiniteMismatch, firstNonFiniteMatch;
  std::uint64_t perceptualFailures = 0;  ///< pixels failing Yee's test (with DiffOptions::perceptual)
  std::string conversion;  ///< how an image was converted before comparing ("" when neither was)
  std::string diffImageError;  ///< why the diff image could not be written ("" when it was, or none was asked)
  std::string reportImagesError;  ///< likewise for the report's images
};

DiffReport diffImages(const std::string& pathA, const std::string& pathB, const DiffOptions& options);

}  // namespace spindle
