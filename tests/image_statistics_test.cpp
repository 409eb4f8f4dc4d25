// The image criteria and the z-test of `spindle diff` (image/image_statistics.h), and the
// variance pass they read, against what they must be.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "image/image_statistics.h"
#include "spindle/scene/passes.h"
#include "test_support.h"

namespace spindle {
namespace {

StatImage noiseImage(int w, int h, double mean, double sigma, unsigned seed, double shift = 0) {
  StatImage im;
  im.width = w, im.height = h;
  im.names = {"R"};
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  im.values.assign(1, std::vector<float>(static_cast<size_t>(w * h)));
  im.variance.assign(1, std::vector<float>(static_cast<size_t>(w * h), static_cast<float>(sigma * sigma)));
  for (auto& v : im.values[0]) v = static_cast<float>(mean + shift + noise(rng));
  return im;
}

TEST(ImageStatistics, StudentTwoSidedPMatchesTables) {
  EXPECT_NEAR(studentTwoSidedP(2.228139, 10), 0.05, 1e-6);   // t(0.975, 10)
  EXPECT_NEAR(studentTwoSidedP(12.7062, 1), 0.05, 1e-5);     // t(0.975, 1)
  EXPECT_NEAR(studentTwoSidedP(2.0, 1), 1 - 2 * std::atan(2.0) / 3.141592653589793, 1e-12);  // Cauchy
  EXPECT_NEAR(studentTwoSidedP(1.959964, INFINITY), 0.05, 1e-6);
  EXPECT_NEAR(studentTwoSidedP(-2.228139, 10), 0.05, 1e-6);
  EXPECT_EQ(studentTwoSidedP(0, 5), 1);
  EXPECT_EQ(studentTwoSidedP(INFINITY, 5), 0);
}

TEST(ImageStatistics, DownsampleAveragesTheBlocksAnEdgeBlockWhatItHas) {
  StatImage im;
  im.width = 5, im.height = 3;
  im.names = {"R"};
  im.values = {std::vector<float>(15)};
  im.variance = {std::vector<float>(15, 4.0f)};
  im.samples = std::vector<float>(15, 16.0f);
  for (int i = 0; i < 15; ++i) im.values[0][static_cast<size_t>(i)] = static_cast<float>(i);
  const StatImage d = downsampleImage(im, 2);
  ASSERT_EQ(d.width, 3);
  ASSERT_EQ(d.height, 2);
  EXPECT_FLOAT_EQ(d.values[0][0], (0 + 1 + 5 + 6) / 4.0f);
  EXPECT_FLOAT_EQ(d.values[0][2], (4 + 9) / 2.0f);  // the right edge: one column
  EXPECT_FLOAT_EQ(d.values[0][5], 14.0f);           // the corner: one pixel
  EXPECT_FLOAT_EQ(d.variance[0][0], 4.0f / 4);      // of the mean of 4
  EXPECT_FLOAT_EQ(d.variance[0][5], 4.0f);
  EXPECT_FLOAT_EQ(d.samples[0], 64.0f);
}

TEST(ImageStatistics, BlurKeepsAConstantAndCarriesTheVariance) {
  StatImage im = noiseImage(40, 30, 0.5, 0, 1);
  for (auto& v : im.variance[0]) v = 1;
  const StatImage b = blurImage(im, 1.5);
  double w = 0, w2 = 0;
  for (int k = -5; k <= 5; ++k) w += std::exp(-0.5 * k * k / 2.25), w2 += std::exp(-k * k / 2.25);
  for (size_t i = 0; i < b.values[0].size(); ++i) EXPECT_NEAR(b.values[0][i], 0.5, 1e-6);
  EXPECT_NEAR(b.variance[0][static_cast<size_t>(15 * 40 + 20)], (w2 / (w * w)) * (w2 / (w * w)), 1e-6);  // inside: Σw²/(Σw)², both ways
  EXPECT_GT(b.variance[0][0], b.variance[0][static_cast<size_t>(15 * 40 + 20)]);                         // the corner averages fewer
}

TEST(ImageStatistics, ErrorsOfIdenticalAndShiftedImages) {
  const StatImage a = noiseImage(20, 10, 0.5, 0.1, 3);
  const ImageErrors same = imageErrors(a, a);
  EXPECT_EQ(same.mean, 0);
  EXPECT_TRUE(std::isinf(same.psnr));
  StatImage b = a;
  for (auto& v : b.values[0]) v += 0.01f;
  const ImageErrors e = imageErrors(a, b);
  EXPECT_NEAR(e.mean, 0.01, 1e-6);
  EXPECT_NEAR(e.rms, 0.01, 1e-6);
  EXPECT_NEAR(e.psnr, 40, 1e-3);
  EXPECT_LT(e.bias, 0);  // a - b
}

TEST(ImageStatistics, ZTestPassesNoiseFailsAShiftAndAnOutlier) {
  // Two renders of one image: the same mean, independent noise of the variance they carry.
  int falseAlarms = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const ZTestResult z = zTest(noiseImage(100, 100, 0.5, 0.1, 2 * seed), noiseImage(100, 100, 0.5, 0.1, 2 * seed + 1), 0.01);
    falseAlarms += z.failed(0.01);
    EXPECT_EQ(z.values, 10000u);
  }
  EXPECT_LE(falseAlarms, 3) << "alpha 0.01 over 40 pairs";
  // A shift of a tenth of the noise: no pixel shows it; the image does.
  const ZTestResult shifted = zTest(noiseImage(100, 100, 0.5, 0.1, 1), noiseImage(100, 100, 0.5, 0.1, 2, 0.01), 0.01);
  EXPECT_TRUE(shifted.failed(0.01));
  EXPECT_LT(shifted.biasP, 1e-4);
  EXPECT_EQ(shifted.outliers, 0u);
  // One pixel off by 20 sigma: an outlier at the Šidák level.
  StatImage b = noiseImage(100, 100, 0.5, 0.1, 2);
  b.values[0][4321] += 2.0f * std::sqrt(2.0f);
  const ZTestResult outlier = zTest(noiseImage(100, 100, 0.5, 0.1, 1), b, 0.01);
  EXPECT_GE(outlier.outliers, 1u);
  EXPECT_EQ(outlier.worstX, 21);
  EXPECT_EQ(outlier.worstY, 43);
  EXPECT_NEAR(outlier.outlierLevel, 1 - std::pow(0.99, 1.0 / 10000), 1e-12);
}

TEST(ImageStatistics, ZTestSkipsPixelsOfOneSample) {
  StatImage a = noiseImage(10, 10, 0.5, 0.1, 1), b = noiseImage(10, 10, 0.5, 0.1, 2);
  for (auto& v : a.variance[0]) v = INFINITY;  // the variance pass of a 1-sample render
  const ZTestResult z = zTest(a, b, 0.01);
  EXPECT_EQ(z.values, 0u);
  EXPECT_FALSE(z.failed(0.01));
}

// The variance pass bounds the noise: two seeds' difference, weighed by the variances the
// pass gives, has a mean square of at most 1. Independent samples would make it 1; the
// camera's stratified samples (Sobol, multi-jitter) make a pixel's mean closer to the
// truth than the samples' spread says, so it is below (0.13 here): the z-test's outlier
// test is conservative for it, its bias test (against the observed spread) is not affected.
// A variance off by the factor n (of the samples, not of the mean) would put it near 0.01.
TEST(VariancePass, WeighsASeedChangeAtItsOwnNoise) {
  const std::string scene = R"(render: {resolution: [48, 32], samples: 16, seed: SEED, integrator: path, max_depth: 3, passes: [variance]}
camera: {position: [0, -6, 2], look_at: [0, 0, 0.8], fov: 40}
lights: [{type: directional, direction: [-0.4, 0.3, -0.8], intensity: 2}]
background: {top: [0.3, 0.4, 0.7], bottom: [0.6, 0.6, 0.6]}
materials: {m: {color: [0.7, 0.5, 0.3]}}
shapes: {ball: {profile: [[0, -1], [0.7, -0.7], [1, 0], [0.7, 0.7], [0, 1]], smooth: true, segments: 32}}
objects: [{name: b, shape: ball, material: m, translation: [0, 0, 1]}]
)";
  auto withSeed = [&](int seed) {
    std::string s = scene;
    s.replace(s.find("SEED"), 4, std::to_string(seed));
    return test::renderOne(s);
  };
  const Framebuffer a = withSeed(0), b = withSeed(1);
  const auto &va = a.pass(Pass::Variance), &vb = b.pass(Pass::Variance);
  ASSERT_EQ(va.size(), 3 * a.pixelCount());
  double sum = 0;
  int n = 0;
  for (size_t p = 0; p < a.pixelCount(); ++p)
    for (size_t c = 0; c < 3; ++c) {
      const double d = a.rgba[4 * p + c] - b.rgba[4 * p + c], v = va[3 * p + c] + vb[3 * p + c];
      ASSERT_GE(va[3 * p + c], 0);
      if (v > 0) sum += d * d / v, ++n;
      else EXPECT_EQ(d, 0) << "no spread in either, yet a difference, at pixel " << p;  // (the sky: every sample the same)
    }
  ASSERT_GT(n, 1500);
  EXPECT_LT(sum / n, 1.2) << "the mean of t² over " << n << " values";
  EXPECT_GT(sum / n, 0.05) << "the mean of t² over " << n << " values";
  // One sample: no spread to measure.
  std::string one = scene;
  one.replace(one.find("samples: 16"), 11, "samples: 1");
  one.replace(one.find("SEED"), 4, "0");
  const Framebuffer single = test::renderOne(one);
  EXPECT_TRUE(std::isinf(single.pass(Pass::Variance)[0]));
}

}  // namespace
}  // namespace spindle
