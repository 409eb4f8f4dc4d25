#include "image/image_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spindle {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

size_t at(const StatImage& im, int x, int y) { return static_cast<size_t>(y) * static_cast<size_t>(im.width) + static_cast<size_t>(x); }

StatImage shapedLike(const StatImage& in, int width, int height) {
  StatImage out;
  out.width = width;
  out.height = height;
  out.names = in.names;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  out.values.assign(in.values.size(), std::vector<float>(n));
  out.variance.assign(in.variance.size(), std::vector<float>(n));
  if (!in.samples.empty()) out.samples.assign(n, 0.0f);
  return out;
}

/// The continued fraction of the regularised incomplete beta function (Lentz's method).
double betaFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d;
    c = 1 + aa / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d;
    c = 1 + aa / c;
    if (std::abs(d) < kTiny) d = kTiny;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1) < kEps) break;
  }
  return h;
}

/// I_x(a, b), the regularised incomplete beta function.
double incompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * betaFraction(a, b, x) / a;
  return 1 - front * betaFraction(b, a, 1 - x) / b;
}

}  // namespace

double studentTwoSidedP(double t, double df) {
  if (std::isnan(t)) return 1;
  if (std::isinf(t)) return 0;
  if (!(df < 1e7)) return std::erfc(std::abs(t) / std::sqrt(2.0));
  return incompleteBeta(df / 2, 0.5, df / (df + t * t));
}

StatImage downsampleImage(const StatImage& in, int n) {
  if (n <= 1) return in;
  StatImage out = shapedLike(in, (in.width + n - 1) / n, (in.height + n - 1) / n);
  for (int by = 0; by < out.height; ++by)
    for (int bx = 0; bx < out.width; ++bx) {
      const int x0 = bx * n, y0 = by * n, x1 = std::min(in.width, x0 + n), y1 = std::min(in.height, y0 + n);
      const double k = static_cast<double>((x1 - x0) * (y1 - y0));
      const size_t o = at(out, bx, by);
      for (size_t c = 0; c < in.values.size(); ++c) {
        double sum = 0, var = 0;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            sum += in.values[c][at(in, x, y)];
            if (!in.variance.empty()) var += in.variance[c][at(in, x, y)];
          }
        out.values[c][o] = static_cast<float>(sum / k);
        if (!in.variance.empty()) out.variance[c][o] = static_cast<float>(var / (k * k));
      }
      if (!in.samples.empty()) {
        double s = 0;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) s += in.samples[at(in, x, y)];
        out.samples[o] = static_cast<float>(s);
      }
    }
  return out;
}

StatImage blurImage(const StatImage& in, double sigma) {
  if (!(sigma > 0)) return in;
  const int radius = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> w(static_cast<size_t>(radius) + 1);
  for (int k = 0; k <= radius; ++k) w[static_cast<size_t>(k)] = std::exp(-0.5 * k * k / (sigma * sigma));
  // One direction at a time (the Gaussian is separable, and so is Σw²v / (Σw)²).
  auto pass = [&](const StatImage& src, bool horizontal) {
    StatImage dst = shapedLike(src, src.width, src.height);
    dst.samples = src.samples;
    for (int y = 0; y < src.height; ++y)
      for (int x = 0; x < src.width; ++x) {
        const int along = horizontal ? x : y, size = horizontal ? src.width : src.height;
        const int lo = std::max(0, along - radius), hi = std::min(size - 1, along + radius);
        for (size_t c = 0; c < src.values.size(); ++c) {
          double sum = 0, weights = 0, var = 0;
          for (int k = lo; k <= hi; ++k) {
            const double wk = w[static_cast<size_t>(std::abs(k - along))];
            const size_t i = horizontal ? at(src, k, y) : at(src, x, k);
            sum += wk * src.values[c][i];
            weights += wk;
            if (!src.variance.empty()) var += wk * wk * src.variance[c][i];
          }
          dst.values[c][at(src, x, y)] = static_cast<float>(sum / weights);
          if (!src.variance.empty()) dst.variance[c][at(src, x, y)] = static_cast<float>(var / (weights * weights));
        }
      }
    return dst;
  };
  return pass(pass(in, true), false);
}

ImageErrors imageErrors(const StatImage& a, const StatImage& b) {
  ImageErrors e;
  double sum = 0, squares = 0, signedSum = 0, magnitude = 0;
  for (size_t c = 0; c < a.values.size() && c < b.values.size(); ++c)
    for (size_t i = 0; i < a.values[c].size(); ++i) {
      const double x = a.values[c][i], y = b.values[c][i];
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      const double d = x - y;
      sum += std::abs(d), squares += d * d, signedSum += d, magnitude += std::abs(x);
      ++e.values;
    }
  if (e.values == 0) return e;
  const double n = static_cast<double>(e.values);
  e.mean = sum / n;
  e.rms = std::sqrt(squares / n);
  e.psnr = e.rms > 0 ? 20 * std::log10(1 / e.rms) : kInf;
  e.bias = magnitude > 0 ? signedSum / magnitude : signedSum / n;
  return e;
}

ZTestResult zTest(const StatImage& a, const StatImage& b, double alpha) {
  ZTestResult r;
  const size_t pixels = static_cast<size_t>(a.width) * static_cast<size_t>(a.height);
  const size_t channels = std::min(a.values.size(), b.values.size());
  // Per value: its t and degrees of freedom; false where it tells nothing (a non-finite
  // value, which the non-finite rule judges, or a pixel of one sample: no variance).
  auto statistic = [&](size_t c, size_t i, double& t, double& df) {
    const double x = a.values[c][i], y = b.values[c][i], va = a.variance[c][i], vb = b.variance[c][i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(va) || !std::isfinite(vb)) return false;
    const double d = x - y, s2 = std::max(0.0, va) + std::max(0.0, vb);
    if (!(s2 > 0)) {
      t = d == 0 ? 0 : std::copysign(kInf, d);
      df = kInf;
      return true;
    }
    t = d / std::sqrt(s2);
    df = kInf;
    if (!a.samples.empty() && !b.samples.empty()) {
      const double na = a.samples[i], nb = b.samples[i];
      const double denominator = (na > 1 ? va * va / (na - 1) : 0) + (nb > 1 ? vb * vb / (nb - 1) : 0);
      if (denominator > 0) df = s2 * s2 / denominator;
    }
    return true;
  };
  double t = 0, df = 0;
  for (size_t c = 0; c < channels; ++c)
    for (size_t i = 0; i < pixels; ++i)
      if (statistic(c, i, t, df)) ++r.values;
  if (r.values == 0) return r;
  r.outlierLevel = -std::expm1(std::log1p(-alpha) / static_cast<double>(r.values));  // 1 - (1 - alpha)^(1/n), without cancellation
  double sum = 0, squares = 0;
  unsigned long long tested = 0;
  for (size_t i = 0; i < pixels; ++i) {
    double pixelSum = 0;
    int pixelCount = 0;
    for (size_t c = 0; c < channels; ++c) {
      if (!statistic(c, i, t, df)) continue;
      const double p = studentTwoSidedP(t, df);
      if (p < r.smallestP) {
        r.smallestP = p;
        r.worstX = static_cast<int>(i % static_cast<size_t>(a.width));
        r.worstY = static_cast<int>(i / static_cast<size_t>(a.width));
        r.worstChannel = c < a.names.size() ? a.names[c] : "";
      }
      if (p < r.outlierLevel) ++r.outliers;
      pixelSum += std::clamp(t, -50.0, 50.0);  // (an infinite t is an outlier; the mean stays finite)
      ++pixelCount;
    }
    if (pixelCount == 0) continue;
    // The channels of a pixel come from the same paths: their mean is one observation.
    const double m = pixelSum / pixelCount;
    sum += m, squares += m * m;
    ++tested;
  }
  if (tested < 2) return r;
  const double n = static_cast<double>(tested), mean = sum / n;
  const double spread = std::sqrt(std::max(0.0, (squares - n * mean * mean) / (n - 1)));
  r.bias = spread > 0 ? mean / (spread / std::sqrt(n)) : mean == 0 ? 0 : std::copysign(kInf, mean);
  r.biasP = std::erfc(std::abs(r.bias) / std::sqrt(2.0));
  return r;
}

}  // namespace spindle
