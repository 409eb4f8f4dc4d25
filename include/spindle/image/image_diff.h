#pragma once
/// Image comparison with idiff's semantics (OpenImageIO's compare underneath), plus a
/// check that idiff lacks: a NaN or infinity where the other image is finite fails.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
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
  /// idiff's per-pixel criteria above, the fail ones (fail, failRelative, failPercent,
  /// hardFail, allowFailures) and the warn ones: on unless the command line gave image
  /// criteria (below) and none of that group.
  bool perPixelFail = true, perPixelWarn = true;
  /// NaN at the same pixel and channel of both images: false, the image fails (a
  /// renderer that writes NaN is broken); true, they match; or only in the channels
  /// named in nanMatchChannels. Equal infinities of one sign always match (IEEE: they
  /// are equal values), so a depth pass's +inf sky is no failure.
  bool nanMatch = false;
  std::vector<std::string> nanMatchChannels;
  /// The image criteria, over the colour channels (R, G, B where compared, else every
  /// compared channel) after the filter: off where NaN (fail/warn when the mean or RMS
  /// error is above, or the PSNR below).
  double failMean = kOff, warnMean = kOff, failRms = kOff, warnRms = kOff, minPsnr = kOff, warnPsnr = kOff;
  /// The filter of the image criteria: N×N box means, or a Gaussian of this sigma (pixels).
  int downsample = 1;
  double blur = 0;
  /// The z-test's alpha (0: off): both images need the variance pass (image_statistics.h).
  double ztest = 0;
  /// A comparison that needs a conversion (PNG against EXR) is a mismatch.
  bool sameFormat = false;
  static constexpr double kOff = std::numeric_limits<double>::quiet_NaN();
  bool imageCriteria() const {
    for (double v : {failMean, warnMean, failRms, warnRms, minPsnr, warnPsnr})
      if (!std::isnan(v)) return true;
    return ztest > 0;
  }
  /// Whether NaN meeting NaN in `channel` matches.
  bool nanMatches(const std::string& channel) const {
    if (nanMatch) return true;
    for (const auto& c : nanMatchChannels)
      if (c == channel) return true;
    return false;
  }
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
  /// With reportImages: a copy of each at most this many pixels on its longest side too
  /// (`a_small.jpg`...), for pages of many frames; 0: none.
  int reportThumbnail = 0;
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
  /// What decided the verdict: the criterion (a threshold's JSON key: "fail", "hardfail",
  /// "fail_mean", "ztest"...; or "nonfinite", "nan", "size", "channels", "format",
  /// "unreadable"), the measured value and the limit it crossed (NaN where none applies).
  /// Empty for a pass.
  struct Reason {
    std::string criterion;
    double value = std::numeric_limits<double>::quiet_NaN(), limit = std::numeric_limits<double>::quiet_NaN();
  };
  Reason reason;
  /// Every criterion crossed, failures first (reason is the first).
  std::vector<Reason> reasons;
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
  std::uint64_t infMatches = 0;           ///< of which equal infinities (always a match)
  std::uint64_t nanFailures = 0;          ///< NaN meeting NaN in a channel nan_match does not cover
  /// Up to 64 places of non-finite values that fail, for the report's markers.
  std::vector<std::pair<int, int>> nonFiniteFailures;
  /// Where, in scan order, the first non-finite value is in either image, the first that
  /// meets another value, and the first that meets itself (x = -1: none).
  struct Place {
    int x = -1, y = -1;
    std::string channel;
    bool found() const { return x >= 0; }
  };
  Place firstNonFinite, firstNonFiniteMismatch, firstNonFiniteMatch;
  std::uint64_t perceptualFailures = 0;  ///< pixels failing Yee's test (with DiffOptions::perceptual)
  /// The image criteria's measures (with DiffOptions::imageCriteria or a filter): of the
  /// colour channels after the filter, at filteredWidth × filteredHeight.
  bool imageMeasured = false;
  double imageMeanError = 0, imageRmsError = 0, imagePsnr = 0, imageBias = 0;
  int filteredWidth = 0, filteredHeight = 0;
  /// The z-test's (DiffOptions::ztest > 0).
  bool ztestMade = false;
  double ztestBias = 0, ztestBiasP = 1, ztestOutlierLevel = 0, ztestSmallestP = 1;
  std::uint64_t ztestOutliers = 0, ztestValues = 0;
  int ztestWorstX = -1, ztestWorstY = -1;
  std::string ztestWorstChannel;
  std::string conversion;  ///< how an image was converted before comparing ("" when neither was)
  std::string diffImageError;  ///< why the diff image could not be written ("" when it was, or none was asked)
  std::string reportImagesError;  ///< likewise for the report's images
};

DiffReport diffImages(const std::string& pathA, const std::string& pathB, const DiffOptions& options);

}  // namespace spindle
