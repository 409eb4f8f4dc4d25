#pragma once
/// Image comparison with idiff's semantics (OpenImageIO's compare underneath), plus a
/// check that idiff lacks: a NaN or infinity where the other image is finite fails.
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
  std::vector<std::string> channels;  ///< compare only these (by name); empty = all
  std::string diffImage;              ///< write |A - B| × diffScale here
  double diffScale = 1;
};

struct DiffReport {
  DiffVerdict verdict = DiffVerdict::Pass;
  std::string message;  ///< why, for mismatches and unreadable files
  int width = 0, height = 0;
  std::vector<std::string> channels;
  double meanError = 0, rmsError = 0, psnr = 0, maxError = 0;
  int maxX = 0, maxY = 0;
  std::string maxChannel;
  std::vector<float> maxValuesA, maxValuesB;  ///< the compared channels at the max-error pixel
  std::uint64_t pixels = 0, warnPixels = 0, failPixels = 0;
  std::uint64_t nonFiniteMismatches = 0;  ///< values NaN/inf in one image, finite in the other
  std::string diffImageError;  ///< why the diff image could not be written ("" when it was, or none was asked)
};

DiffReport diffImages(const std::string& pathA, const std::string& pathB, const DiffOptions& options);

}  // namespace spindle
