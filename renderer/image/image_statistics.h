#pragma once
// The image-wide criteria of `spindle diff` (and of suites), which tolerate Monte-Carlo
// noise where per-pixel ones cannot: mean, RMS and PSNR of the colour after an optional
// box downsample or Gaussian blur, and a statistical test of two renders against their
// own variance passes (in the spirit of Mitsuba 3's render tests). Plain arrays in and
// numbers out: the image module calls these on what OpenImageIO read, the tests on
// images they make.
#include <string>
#include <vector>

namespace spindle {

/// Some channels of an image, planar: values[c][y * width + x].
struct StatImage {
  int width = 0, height = 0;
  std::vector<std::string> names;
  std::vector<std::vector<float>> values;
  /// Per channel, the variance of each pixel's value (the `variance` pass); empty: none.
  std::vector<std::vector<float>> variance;
  /// Per pixel, the samples its value is the mean of (the `samples` pass, or the header's
  /// spindle:samples everywhere); empty: unknown (the test then takes its statistic as
  /// normal, as for many samples).
  std::vector<float> samples;
};

/// N×N box means (an edge block averages the pixels it has); variances are carried as the
/// variance of the block's mean, samples summed. N = 1: the image as it is.
StatImage downsampleImage(const StatImage& image, int n);
/// A Gaussian blur of standard deviation `sigma` pixels (to 3 sigma, renormalised at the
/// edges); variances carried as Σw²v / (Σw)². sigma = 0: the image as it is.
StatImage blurImage(const StatImage& image, double sigma);

/// |a − b| over every channel and pixel where both are finite.
struct ImageErrors {
  double mean = 0, rms = 0;
  double psnr = 0;  ///< 20 log10(1 / rms) (peak 1, as idiff); +inf for identical values
  /// The signed mean of a − b relative to the mean of |a|: a global shift (a brighter
  /// light) shows here, noise averages out.
  double bias = 0;
  unsigned long long values = 0;
};
ImageErrors imageErrors(const StatImage& a, const StatImage& b);

/// The z-test of two renders of one scene at their own noise: per value, Welch's
/// t = (a − b) / sqrt(var a + var b). A bias test (the mean of each pixel's t over its
/// channels, against the spread of those means: a one-sample t-test over the pixels) fails
/// a shift that the noise cannot explain; an outlier test fails any value whose two-sided
/// p (Student's t at Welch–Satterthwaite's degrees of freedom) is below the Šidák-
/// corrected level 1 − (1 − alpha)^(1/values).
struct ZTestResult {
  double bias = 0;      ///< the bias test's statistic (standard normal under the null)
  double biasP = 1;     ///< its two-sided p-value; fails below alpha
  double outlierLevel = 0;  ///< the Šidák-corrected per-value level
  double smallestP = 1;     ///< the smallest per-value p
  int worstX = -1, worstY = -1;
  std::string worstChannel;
  unsigned long long outliers = 0, values = 0;
  bool failed(double alpha) const { return biasP < alpha || outliers > 0; }
};
/// Needs variances in both; `alpha` in (0, 1).
ZTestResult zTest(const StatImage& a, const StatImage& b, double alpha);

/// The two-sided p-value of Student's t with `df` degrees of freedom (df = inf: normal).
double studentTwoSidedP(double t, double df);

}  // namespace spindle
