// The image module (spindle-oiio.so; see image_module.h and module_loader.h): OpenImageIO reads any image and
// compares images for `spindle diff`. The comparison is OpenImageIO's
// ImageBufAlgo::compare; the verdict follows idiff's documented rules, and where idiff
// 2.4 departs from them (README.md, "Image diff") the rules win.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <future>
#include <limits>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "image/image_module.h"
#include "image/image_statistics.h"
#include "image/oiio_display.h"
#include "image/srgb_curve.h"
#include "image/module_entry.h"
#include "spindle/support/atomic_file.h"
#include "spindle/error.h"

namespace spindle {

PreviewMade makePreview(const PreviewJob& job);  // oiio_preview.cpp

namespace {

ImageData readImageWithOiio(const std::string& path) {
  // No thread pool of OpenImageIO's own (nor OpenEXR's) for reading: the caller reads
  // images before it renders, and a pool's threads, started under a memory limit that
  // cannot map their stacks, ended the process (std::terminate) instead of failing.
  static const bool serial = [] { return OIIO::attribute("threads", 1) && OIIO::attribute("exr_threads", 1); }();
  (void)serial;
  // Read the stored values as they are: no premultiplication of PNG colour by alpha.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError("cannot read image '" + path + "': " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  ImageData img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.channelnames;
  img.floating = spec.format.is_floating_point();
  img.pixels.resize(static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height) * static_cast<size_t>(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError("cannot read image '" + path + "': " + in->geterror());
  for (const auto& attr : spec.extra_attribs) img.attributes[attr.name().string()] = attr.get_string();
  // A multi-part EXR (Spindle's rgba and data parts): the parts of the same size are one
  // image, their channels side by side in the parts' order.
  for (int sub = 1; in->seek_subimage(sub, 0); ++sub) {
    const OIIO::ImageSpec& more = in->spec();
    if (more.width != img.width || more.height != img.height) continue;
    std::vector<float> extra(static_cast<size_t>(more.width) * static_cast<size_t>(more.height) * static_cast<size_t>(more.nchannels));
    if (!in->read_image(sub, 0, 0, more.nchannels, OIIO::TypeDesc::FLOAT, extra.data()))
      throw InputError("cannot read image '" + path + "' (part " + std::to_string(sub + 1) + "): " + in->geterror());
    const size_t before = img.channels.size(), added = static_cast<size_t>(more.nchannels), n = img.pixels.size() / before;
    std::vector<float> merged(n * (before + added));
    for (size_t i = 0; i < n; ++i) {
      std::copy_n(&img.pixels[i * before], before, &merged[i * (before + added)]);
      std::copy_n(&extra[i * added], added, &merged[i * (before + added) + before]);
    }
    img.pixels = std::move(merged);
    img.channels.insert(img.channels.end(), more.channelnames.begin(), more.channelnames.end());
    for (const auto& attr : more.extra_attribs) img.attributes.emplace(attr.name().string(), attr.get_string());
  }
  in->close();
  return img;
}

bool load(const std::string& path, OIIO::ImageBuf& buf, DiffReport& report) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    // Told apart from a file that is there and damaged: a missing frame is a different fix.
    report.verdict = DiffVerdict::Unreadable;
    report.message = "no such file: '" + path + "'";
    report.reason = {"unreadable"};
    return false;
  }
  buf.reset(path);
  auto failed = [&](const OIIO::ImageBuf& b) {
    report.verdict = DiffVerdict::Unreadable;
    report.reason = {"unreadable"};
    std::string e = b.geterror();
    report.message = "cannot read '" + path + "'" + (e.empty() ? "" : ": " + e);
    return false;
  };
  if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) return failed(buf);
  // A multi-part EXR (Spindle's rgba and data parts): the parts of the same size are
  // compared as one image, their channels side by side in the parts' order.
  for (int sub = 1; sub < buf.nsubimages(); ++sub) {
    OIIO::ImageBuf part(path, sub, 0);
    if (!part.read(sub, 0, true, OIIO::TypeDesc::FLOAT)) return failed(part);
    if (part.spec().width != buf.spec().width || part.spec().height != buf.spec().height) continue;
    OIIO::ImageBuf both = OIIO::ImageBufAlgo::channel_append(buf, part);
    if (both.has_error()) return failed(both);
    buf = std::move(both);
  }
  return true;
}

/// The channels of `buf` named in `names`, in that order; false when one is missing.
bool selectChannels(OIIO::ImageBuf& buf, const std::vector<std::string>& names, const std::string& path, DiffReport& report) {
  std::vector<int> order;
  for (const auto& n : names) {
    const int c = buf.spec().channelindex(n);
    if (c < 0) {
      report.verdict = DiffVerdict::Mismatch;
      report.reason = {"channels"};
      report.message = "'" + path + "' has no channel '" + n + "'";
      return false;
    }
    order.push_back(c);
  }
  OIIO::ImageBuf picked = OIIO::ImageBufAlgo::channels(buf, static_cast<int>(order.size()), order, {}, names);
  buf = std::move(picked);
  return true;
}

/// Whether a pair of values of `channel`, one of them NaN or infinite, fails: the same
/// infinity in both is an equal value; NaN in both fails unless nan_match covers the channel.
bool nonFiniteFails(float x, float y, const std::string& channel, const DiffOptions& o) {
  if (std::isinf(x) && x == y) return false;
  return !(std::isnan(x) && std::isnan(y)) || !o.nanMatches(channel);
}

/// Where NaN or infinity meets something else, and where it meets itself (compare()
/// skips them: |NaN - x| > t is false). Equal infinities are equal values; NaN meeting
/// NaN fails unless nan_match covers its channel.
void nonFinite(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const DiffOptions& o, DiffReport& r) {
  const auto sa = OIIO::ImageBufAlgo::computePixelStats(a);
  const auto sb = OIIO::ImageBufAlgo::computePixelStats(b);
  bool any = false;
  for (size_t c = 0; c < sa.nancount.size(); ++c)
    any |= sa.nancount[c] || sa.infcount[c] || sb.nancount[c] || sb.infcount[c];
  if (!any) return;
  // No ImageBufAlgo compares positions of non-finite values: walk the pixels.
  const int nc = a.nchannels();
  OIIO::ImageBuf::ConstIterator<float> ia(a), ib(b);
  for (; !ia.done() && !ib.done(); ++ia, ++ib)
    for (int c = 0; c < nc; ++c) {
      const float x = ia[c], y = ib[c];
      if (std::isfinite(x) && std::isfinite(y)) continue;
      const bool nans = std::isnan(x) && std::isnan(y), infinities = std::isinf(x) && x == y;
      const bool same = nans || infinities;
      const DiffReport::Place here{ia.x(), ia.y(), r.channels[static_cast<size_t>(c)]};
      if (!r.firstNonFinite.found()) r.firstNonFinite = here;
      DiffReport::Place& first = same ? r.firstNonFiniteMatch : r.firstNonFiniteMismatch;
      if (!first.found()) first = here;
      ++(same ? r.nonFiniteMatches : r.nonFiniteMismatches);
      if (infinities) ++r.infMatches;
      const bool fails = nonFiniteFails(x, y, here.channel, o);
      if (nans && fails) ++r.nanFailures;
      if (fails && r.nonFiniteFailures.size() < 64 &&
          (r.nonFiniteFailures.empty() || r.nonFiniteFailures.back() != std::make_pair(here.x, here.y)))
        r.nonFiniteFailures.emplace_back(here.x, here.y);
    }
}

/// sRGB code values to linear light, premultiplied by alpha: what an EXR frame holds.
void linearise(OIIO::ImageBuf& buf) {
  const int nc = buf.nchannels();
  const int alpha = buf.spec().channelindex("A") >= 0 ? buf.spec().channelindex("A") : buf.spec().alpha_channel;
  for (OIIO::ImageBuf::Iterator<float> it(buf); !it.done(); ++it) {
    const float a = alpha >= 0 ? static_cast<float>(it[alpha]) : 1.0f;
    for (int c = 0; c < nc; ++c)
      if (c != alpha) it[c] = srgb::decode(it[c]) * a;
  }
  buf.specmod().attribute("oiio:ColorSpace", "Linear");
}

/// The channel errors the text report does not get from compare(): the 95th percentile
/// of each pixel's largest error, and colour and alpha apart.
void extraMetrics(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, DiffReport& r) {
  const int nc = a.nchannels();
  int rgb[3] = {-1, -1, -1}, alpha = -1;
  for (int c = 0; c < nc; ++c) {
    const std::string& n = r.channels[static_cast<size_t>(c)];
    if (n == "R") rgb[0] = c;
    if (n == "G") rgb[1] = c;
    if (n == "B") rgb[2] = c;
    if (n == "A") alpha = c;
  }
  r.hasColour = rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0;
  r.hasAlpha = alpha >= 0;
  std::vector<float> largest;
  largest.reserve(r.pixels);
  double colourSum = 0, alphaSum = 0, finiteSum = 0, finiteSquares = 0;
  std::uint64_t finiteValues = 0;
  OIIO::ImageBuf::ConstIterator<float> ia(a), ib(b);
  for (; !ia.done() && !ib.done(); ++ia, ++ib) {
    float m = 0;
    for (int c = 0; c < nc; ++c) {
      const float e = std::abs(ia[c] - ib[c]);
      if (!std::isfinite(e)) continue;
      m = std::max(m, e);
      finiteSum += e, finiteSquares += static_cast<double>(e) * e, ++finiteValues;
    }
    largest.push_back(m);
    if (r.hasColour)
      for (int c : rgb) {
        const double e = std::abs(ia[c] - ib[c]);
        if (!std::isfinite(e)) continue;
        colourSum += e, r.colourMaxError = std::max(r.colourMaxError, e);
      }
    if (r.hasAlpha) {
      const double e = std::abs(ia[alpha] - ib[alpha]);
      if (std::isfinite(e)) alphaSum += e, r.alphaMaxError = std::max(r.alphaMaxError, e);
    }
  }
  const double n = static_cast<double>(r.pixels);
  if (r.firstNonFinite.found()) {
    // compare()'s mean, RMS and PSNR took the NaN in: give those of the finite values.
    const double k = static_cast<double>(std::max<std::uint64_t>(finiteValues, 1));
    r.meanError = finiteSum / k;
    r.rmsError = std::sqrt(finiteSquares / k);
    r.psnr = r.rmsError > 0 ? 20 * std::log10(1 / r.rmsError) : std::numeric_limits<double>::infinity();
  }
  r.colourMeanError = r.hasColour ? colourSum / (3 * n) : 0;
  r.alphaMeanError = r.hasAlpha ? alphaSum / n : 0;
  if (!largest.empty()) {
    const size_t k = std::min(largest.size() - 1, static_cast<size_t>(std::ceil(0.95 * static_cast<double>(largest.size()))) - 1);
    std::nth_element(largest.begin(), largest.begin() + static_cast<std::ptrdiff_t>(k), largest.end());
    r.p95Error = largest[k];
  }
}

/// |A − B| of the colour channels (opaque RGB) when they are compared; else of every
/// compared channel.
OIIO::ImageBuf differenceImage(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const DiffReport& r) {
  OIIO::ImageBuf d = OIIO::ImageBufAlgo::absdiff(a, b);
  if (r.hasColour) {
    const int order[3] = {a.spec().channelindex("R"), a.spec().channelindex("G"), a.spec().channelindex("B")};
    d = OIIO::ImageBufAlgo::channels(d, 3, order, {}, {"R", "G", "B"});
  }
  d.specmod().extra_attribs.clear();
  d.specmod().attribute("DateTime", "2000:01:01 00:00:00");
  return d;
}

/// Writes `buf` (as `type`, else its own) in the format its extension names. A PNG is
/// deflated at level 1: a report's images are read once, and zlib's default level took
/// most of a report's time for a few per cent of its size. A JPEG (the report's
/// downsized images) takes the colour alone.
void writeBuffer(const OIIO::ImageBuf& buf, const std::string& path, OIIO::TypeDesc type = OIIO::TypeUnknown) {
  writeAtomically(path, [&](const std::string& tmp) {
    const std::string ext = std::filesystem::path(path).extension().string().substr(1);
    auto out = OIIO::ImageOutput::create(ext);
    if (!out) throw RenderError("no writer for ." + ext + ": " + OIIO::geterror());
    const bool jpeg = ext == "jpg";
    const OIIO::ImageBuf rgb = jpeg && buf.nchannels() > 3 ? OIIO::ImageBufAlgo::channels(buf, 3, {0, 1, 2}) : OIIO::ImageBuf();
    const OIIO::ImageBuf& src = jpeg && buf.nchannels() > 3 ? rgb : buf;
    OIIO::ImageSpec spec = src.spec();
    if (type != OIIO::TypeUnknown) spec.set_format(type);
    spec.attribute("png:compressionLevel", 1);
    if (jpeg) spec.attribute("CompressionQuality", 85);
    if (!out->open(tmp, spec) || !src.write(out.get()) || !out->close()) throw RenderError(out->geterror());
  });
}

/// One of the report's images: `path`, and with a thumbnail size (its longest side),
/// a downsized JPEG copy beside it (`a.png` → `a_small.jpg`) for pages of many frames.
void writeReportImage(const OIIO::ImageBuf& buf, const std::string& path, int thumbnail) {
  writeBuffer(buf, path, OIIO::TypeDesc::UINT8);
  const int w = buf.spec().width, h = buf.spec().height;
  if (thumbnail <= 0) return;
  const double k = std::min(1.0, static_cast<double>(thumbnail) / std::max(w, h));
  const int tw = std::max(1, static_cast<int>(std::lround(w * k))), th = std::max(1, static_cast<int>(std::lround(h * k)));
  OIIO::ImageBuf small = k < 1 ? OIIO::ImageBufAlgo::resize(buf, "box", 0, OIIO::ROI(0, tw, 0, th, 0, 1, 0, buf.nchannels())) : buf;
  writeBuffer(small, path.substr(0, path.size() - 4) + "_small.jpg", OIIO::TypeDesc::UINT8);
}

/// The heat map of the report (image_diff.h, heatLevel): black, purple, red, orange,
/// yellow, white.
OIIO::ImageBuf heatMap(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const DiffReport& r, const DiffOptions& o) {
  static const float ramp[6][3] = {{0, 0, 0}, {0.23f, 0.05f, 0.45f}, {0.75f, 0.1f, 0.35f}, {0.98f, 0.45f, 0.05f}, {0.99f, 0.9f, 0.2f}, {1, 1, 1}};
  std::vector<int> use;
  for (const char* n : {"R", "G", "B"})
    if (a.spec().channelindex(n) >= 0) use.push_back(a.spec().channelindex(n));
  if (use.empty())
    for (int c = 0; c < a.nchannels(); ++c)
      if (r.channels[static_cast<size_t>(c)] != "A" || a.nchannels() == 1) use.push_back(c);
  OIIO::ImageBuf out(OIIO::ImageSpec(r.width, r.height, 3, OIIO::TypeDesc::FLOAT));  // iterated as float; written as 8 bit
  OIIO::ImageBuf::ConstIterator<float> ia(a), ib(b);
  OIIO::ImageBuf::Iterator<float> io(out);
  for (; !ia.done(); ++ia, ++ib, ++io) {
    double e = 0;
    bool bad = false;
    for (int c : use) {
      const float x = ia[c], y = ib[c];
      if (std::isfinite(x) && std::isfinite(y)) e = std::max(e, static_cast<double>(std::abs(x - y)));
      else bad |= nonFiniteFails(x, y, r.channels[static_cast<size_t>(c)], o);
    }
    float rgb[3];
    if (bad) rgb[0] = 0, rgb[1] = 1, rgb[2] = 1;  // non-finite values that fail: cyan
    else if (e == 0) rgb[0] = rgb[1] = rgb[2] = 0;
    else {
      const double t = 0.2 + 0.8 * heatLevel(e);  // above black from the smallest error on
      const double u = t * 5;
      const int k = std::min(4, static_cast<int>(u));
      const float f = static_cast<float>(u - k);
      for (int c = 0; c < 3; ++c) rgb[c] = ramp[k][c] + f * (ramp[k + 1][c] - ramp[k][c]);
    }
    for (int c = 0; c < 3; ++c) io[c] = rgb[c];
  }
  // A ring around each failing NaN or infinity: one cyan pixel is easy to miss.
  for (const auto& [px, py] : r.nonFiniteFailures)
    for (int y = py - 6; y <= py + 6; ++y)
      for (int x = px - 6; x <= px + 6; ++x) {
        const int d2 = (x - px) * (x - px) + (y - py) * (y - py);
        if (x < 0 || y < 0 || x >= r.width || y >= r.height || d2 < 16 || d2 > 36) continue;
        const float cyan[3] = {0, 1, 1};
        out.setpixel(x, y, cyan, 3);
      }
  return out;
}

/// |ΔA| as grey, linear (1 = fully covered against empty).
OIIO::ImageBuf alphaDifference(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b) {
  const int ca = a.spec().channelindex("A"), cb = b.spec().channelindex("A");
  OIIO::ImageBuf out(OIIO::ImageSpec(a.spec().width, a.spec().height, 3, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBuf::ConstIterator<float> ia(a), ib(b);
  OIIO::ImageBuf::Iterator<float> io(out);
  for (; !ia.done(); ++ia, ++ib, ++io) {
    float d = std::abs(ia[ca] - ib[cb]);
    if (!std::isfinite(d)) d = 1;
    for (int c = 0; c < 3; ++c) io[c] = std::min(d, 1.0f);
  }
  return out;
}

/// One channel of `buf` as a plane.
std::vector<float> plane(const OIIO::ImageBuf& buf, int channel) {
  const OIIO::ImageSpec& s = buf.spec();
  std::vector<float> out(static_cast<size_t>(s.width) * static_cast<size_t>(s.height));
  buf.get_pixels(OIIO::ROI(0, s.width, 0, s.height, 0, 1, channel, channel + 1), OIIO::TypeDesc::FLOAT, out.data());
  return out;
}

/// The channels the image criteria measure: R, G, B where compared, else every compared one.
std::vector<std::string> colourChannels(const OIIO::ImageBuf& buf, const DiffOptions& o) {
  const std::vector<std::string>& compared = o.channels.empty() ? buf.spec().channelnames : o.channels;
  std::vector<std::string> rgb;
  for (const char* n : {"R", "G", "B"})
    if (std::find(compared.begin(), compared.end(), n) != compared.end()) rgb.push_back(n);
  return rgb.size() == 3 ? rgb : compared;
}

/// What the image criteria and the z-test read of one image: its colour channels and,
/// for the z-test, their variance pass and the samples per pixel. False (unreadable)
/// when the z-test needs a variance pass the image lacks.
bool statImage(const OIIO::ImageBuf& buf, const std::vector<std::string>& names, bool variance, const std::string& path,
               StatImage& out, DiffReport& r) {
  const OIIO::ImageSpec& s = buf.spec();
  out.width = s.width;
  out.height = s.height;
  out.names = names;
  for (const std::string& n : names) out.values.push_back(plane(buf, s.channelindex(n)));
  if (!variance) return true;
  for (const std::string& n : names) {
    const int c = s.channelindex("variance." + n);
    if (c < 0) {
      r.verdict = DiffVerdict::Unreadable;
      r.reason = {"variance"};
      r.message = "'" + path + "' has no channel 'variance." + n + "': --ztest weighs differences against the variance pass "
                  "(render.passes: [variance]; a suite's --update writes its references with it)";
      return false;
    }
    out.variance.push_back(plane(buf, c));
  }
  if (const int c = s.channelindex("samples"); c >= 0) out.samples = plane(buf, c);
  else if (const int n = s.get_int_attribute("spindle:samples", 0); n > 0)
    out.samples.assign(static_cast<size_t>(s.width) * static_cast<size_t>(s.height), static_cast<float>(n));
  return true;
}

/// The verdict from everything measured, with every criterion crossed (failures first).
void judge(const DiffOptions& o, DiffReport& r) {
  using Reason = DiffReport::Reason;
  std::vector<Reason> fails, warns;
  const double n = static_cast<double>(r.pixels);
  auto percent = [&](std::uint64_t k) { return 100.0 * static_cast<double>(k) / n; };
  if (r.nonFiniteMismatches > 0) fails.push_back({"nonfinite", static_cast<double>(r.nonFiniteMismatches), 0});
  if (r.nanFailures > 0) fails.push_back({"nan_match", static_cast<double>(r.nanFailures), 0});
  // idiff's rules. Failing pixels up to allowFailures are let through: they neither fail
  // nor warn, and the largest error (theirs) is not held against the hard limits.
  const bool excused = o.perPixelFail && r.failPixels > 0 && r.failPixels <= o.allowFailures;
  if (!excused) {
    if (o.perPixelFail && static_cast<double>(r.failPixels) > o.failPercent / 100 * n)
      fails.push_back({"failpercent", percent(r.failPixels), o.failPercent});
    if (r.maxError > o.hardFail) fails.push_back({"hardfail", r.maxError, o.hardFail});
  }
  if (o.perceptual && static_cast<double>(r.perceptualFailures) > o.failPercent / 100 * n)
    fails.push_back({"perceptual", percent(r.perceptualFailures), o.failPercent});
  if (r.imageMeasured) {
    if (r.imageMeanError > o.failMean) fails.push_back({"fail_mean", r.imageMeanError, o.failMean});
    if (r.imageRmsError > o.failRms) fails.push_back({"fail_rms", r.imageRmsError, o.failRms});
    if (r.imagePsnr < o.minPsnr) fails.push_back({"min_psnr", r.imagePsnr, o.minPsnr});
  }
  if (r.ztestMade) {
    if (r.ztestBiasP < o.ztest) fails.push_back({"ztest", r.ztestBiasP, o.ztest});
    if (r.ztestOutliers > 0) fails.push_back({"ztest_outlier", r.ztestSmallestP, r.ztestOutlierLevel});
  }
  const double warnPixels = static_cast<double>(excused ? r.warnPixels - r.failPixels : r.warnPixels);
  if (o.perPixelWarn && warnPixels > o.warnPercent / 100 * n) warns.push_back({"warnpercent", 100.0 * warnPixels / n, o.warnPercent});
  if (!excused && r.maxError > o.hardWarn) warns.push_back({"hardwarn", r.maxError, o.hardWarn});
  if (r.imageMeasured) {
    if (r.imageMeanError > o.warnMean) warns.push_back({"warn_mean", r.imageMeanError, o.warnMean});
    if (r.imageRmsError > o.warnRms) warns.push_back({"warn_rms", r.imageRmsError, o.warnRms});
    if (r.imagePsnr < o.warnPsnr) warns.push_back({"warn_psnr", r.imagePsnr, o.warnPsnr});
  }
  r.verdict = !fails.empty() ? DiffVerdict::Fail : !warns.empty() ? DiffVerdict::Warn : DiffVerdict::Pass;
  r.reasons = fails;
  r.reasons.insert(r.reasons.end(), warns.begin(), warns.end());
  if (!r.reasons.empty()) r.reason = r.reasons.front();
}

DiffReport diffWithOiio(const std::string& pathA, const std::string& pathB, const DiffOptions& o) {
  DiffReport r;
  OIIO::ImageBuf a, b;
  if (!load(pathA, a, r) || !load(pathB, b, r)) return r;
  const OIIO::ImageSpec &sa = a.spec(), &sb = b.spec();
  if (sa.width != sb.width || sa.height != sb.height) {
    r.verdict = DiffVerdict::Mismatch;
    r.reason = {"size"};
    r.message = "sizes differ: " + std::to_string(sa.width) + "x" + std::to_string(sa.height) + " vs " +
                std::to_string(sb.width) + "x" + std::to_string(sb.height);
    return r;
  }
  // The report shows each image as it is, before any conversion.
  OIIO::ImageBuf shownA, shownB;
  if (!o.reportImages.empty()) shownA = displayImage(a, true), shownB = displayImage(b, true);
  // sRGB code values (a PNG) against linear light (an EXR): compare in linear light.
  if (holdsSrgb(a) != holdsSrgb(b)) {
    const bool aIsPng = holdsSrgb(a);
    if (o.sameFormat) {
      r.verdict = DiffVerdict::Mismatch;
      r.reason = {"format"};
      r.message = "formats differ: '" + (aIsPng ? pathA : pathB) + "' holds sRGB code values (8 or 16 bit), '" + (aIsPng ? pathB : pathA) +
                  "' linear light: comparing them needs a conversion, which --same-format refuses";
      return r;
    }
    OIIO::ImageBuf& png = aIsPng ? a : b;
    const bool alpha = png.spec().channelindex("A") >= 0 || png.spec().alpha_channel >= 0;
    linearise(png);
    r.conversion = "'" + (&png == &a ? pathA : pathB) + "' holds sRGB code values: converted to linear light" +
                   (alpha ? " and premultiplied by its alpha" : "") + " to compare with '" + (&png == &a ? pathB : pathA) +
                   "' (a PNG holds nothing above 1: brighter values differ)";
  }
  // The image criteria read the colour (and its variance) before --channels narrows the images.
  const bool measure = o.imageCriteria() || o.downsample > 1 || o.blur > 0;
  StatImage statA, statB;
  std::vector<std::string> colour;
  if (measure) {
    colour = colourChannels(a, o);
    for (const std::string& c : colour)
      if (a.spec().channelindex(c) < 0 || b.spec().channelindex(c) < 0) colour.clear();  // (the channel check below says so)
    if (!colour.empty() &&
        (!statImage(a, colour, o.ztest > 0, pathA, statA, r) || !statImage(b, colour, o.ztest > 0, pathB, statB, r)))
      return r;
  }
  if (!o.channels.empty()) {
    if (!selectChannels(a, o.channels, pathA, r) || !selectChannels(b, o.channels, pathB, r)) return r;
  } else if (sa.channelnames != sb.channelnames) {
    std::string na, nb;
    for (const auto& n : sa.channelnames) na += (na.empty() ? "" : ",") + n;
    for (const auto& n : sb.channelnames) nb += (nb.empty() ? "" : ",") + n;
    r.verdict = DiffVerdict::Mismatch;
    r.reason = {"channels"};
    r.message = "channels differ: " + na + " vs " + nb;
    return r;
  }
  r.width = a.spec().width;
  r.height = a.spec().height;
  r.channels = a.spec().channelnames;
  r.pixels = static_cast<std::uint64_t>(r.width) * static_cast<std::uint64_t>(r.height);

  const auto cr = OIIO::ImageBufAlgo::compare(a, b, static_cast<float>(o.fail), static_cast<float>(o.warn),
                                              static_cast<float>(o.failRelative), static_cast<float>(o.warnRelative));
  // cr.error only says that some value failed (OIIO's compare returns "ok" as "within
  // failthresh"): the thresholds are applied below.
  r.meanError = cr.meanerror;
  r.rmsError = cr.rms_error;
  r.psnr = cr.PSNR;
  r.maxError = cr.maxerror;
  r.maxX = cr.maxx;
  r.maxY = cr.maxy;
  r.maxChannel = cr.maxc >= 0 && cr.maxc < static_cast<int>(r.channels.size()) ? r.channels[static_cast<size_t>(cr.maxc)] : "";
  r.maxValuesA.resize(r.channels.size());
  r.maxValuesB.resize(r.channels.size());
  a.getpixel(cr.maxx, cr.maxy, r.maxValuesA.data(), static_cast<int>(r.channels.size()));
  b.getpixel(cr.maxx, cr.maxy, r.maxValuesB.data(), static_cast<int>(r.channels.size()));
  r.warnPixels = cr.nwarn;
  r.failPixels = cr.nfail;
  nonFinite(a, b, o, r);
  extraMetrics(a, b, r);
  if (o.perceptual) {
    OIIO::ImageBufAlgo::CompareResults yee;
    r.perceptualFailures = static_cast<std::uint64_t>(std::max(0, OIIO::ImageBufAlgo::compare_Yee(a, b, yee)));
  }
  if (measure && !colour.empty()) {
    // The filter, then the image criteria (the z-test's filter is the downsample alone:
    // a blur makes neighbours' statistics depend on each other).
    const StatImage fa = blurImage(downsampleImage(statA, o.downsample), o.blur), fb = blurImage(downsampleImage(statB, o.downsample), o.blur);
    const ImageErrors e = imageErrors(fa, fb);
    r.imageMeasured = true;
    r.imageMeanError = e.mean, r.imageRmsError = e.rms, r.imagePsnr = e.psnr, r.imageBias = e.bias;
    r.filteredWidth = fa.width, r.filteredHeight = fa.height;
    if (o.ztest > 0) {
      const ZTestResult z = zTest(fa, fb, o.ztest);
      r.ztestMade = true;
      r.ztestBias = z.bias, r.ztestBiasP = z.biasP, r.ztestOutlierLevel = z.outlierLevel, r.ztestSmallestP = z.smallestP;
      r.ztestOutliers = z.outliers, r.ztestValues = z.values;
      r.ztestWorstX = z.worstX, r.ztestWorstY = z.worstY, r.ztestWorstChannel = z.worstChannel;
    }
  }
  judge(o, r);

  if (!o.diffImage.empty()) {
    OIIO::ImageBuf d = differenceImage(a, b, r);
    if (o.diffScale != 1) d = OIIO::ImageBufAlgo::mul(d, static_cast<float>(o.diffScale));
    try {
      writeBuffer(d, o.diffImage);
    } catch (const std::exception& e) {
      r.diffImageError = e.what();  // the verdict stands; the caller reports this beside it
    }
  }
  if (!o.reportImages.empty()) {
    // The images are encoded side by side: deflating them is most of a report's cost.
    std::vector<std::future<void>> writes;
    const OIIO::ImageBuf heat = heatMap(a, b, r, o);
    const OIIO::ImageBuf alpha = r.alphaMaxError > 0 ? alphaDifference(a, b) : OIIO::ImageBuf();
    const std::pair<const OIIO::ImageBuf*, const char*> images[] = {{&shownA, "a.png"}, {&shownB, "b.png"}, {&heat, "heat.png"}, {&alpha, "alpha.png"}};
    for (const auto& [image, name] : images)
      if (image->initialized())
        writes.push_back(std::async(std::launch::async, [&, image = image, name = name] { writeReportImage(*image, o.reportImages + name, o.reportThumbnail); }));
    for (auto& w : writes) {
      try {
        w.get();
      } catch (const std::exception& e) {
        if (r.reportImagesError.empty()) r.reportImagesError = e.what();
      }
    }
  }
  return r;
}

modules::ModuleStatus displayEntry(const ColorSettings& color, std::shared_ptr<const DisplayTransform>& out, ColorProblem& problem) {
  return modules::guarded([&] { out = makeOcioDisplay(color, problem); });
}

modules::ModuleStatus readImageEntry(const std::string& path, ImageData& out) {
  return modules::guarded([&] { out = readImageWithOiio(path); });
}

modules::ModuleStatus diffImagesEntry(const std::string& a, const std::string& b, const DiffOptions& o, DiffReport& out) {
  return modules::guarded([&] { out = diffWithOiio(a, b, o); });
}

modules::ModuleStatus previewEntry(const PreviewJob& job, PreviewMade& out) {
  return modules::guarded([&] { out = makePreview(job); });
}

const image_module::Api kApi = {modules::headerFor<image_module::Api>(image_module::kAbiVersion),
                                sizeof(ImageData), sizeof(DiffOptions), sizeof(DiffReport), sizeof(PreviewJob), sizeof(PreviewMade),
                                &readImageEntry, &diffImagesEntry, &previewEntry, sizeof(ColorSettings), &displayEntry};

}  // namespace

}  // namespace spindle

SPINDLE_MODULE_ENTRY const spindle::modules::ModuleHeader* spindle_image_module() { return &spindle::kApi.header; }
