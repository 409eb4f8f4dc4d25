// The image module (spindle-oiio.so; see image_module.h and module_loader.h): OpenImageIO reads any image and
// compares images for `spindle diff`. The comparison is OpenImageIO's
// ImageBufAlgo::compare; the verdict follows idiff's documented rules, and where idiff
// 2.4 departs from them (README.md, "Image diff") the rules win.
#include <cmath>
#include <filesystem>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "image/image_module.h"
#include "image/module_entry.h"
#include "spindle/sequence/atomic_file.h"
#include "spindle/error.h"

namespace spindle {

namespace {

ImageData readImageWithOiio(const std::string& path) {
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
  img.pixels.resize(static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height) * static_cast<size_t>(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError("cannot read image '" + path + "': " + in->geterror());
  for (const auto& attr : spec.extra_attribs) img.attributes[attr.name().string()] = attr.get_string();
  in->close();
  return img;
}

bool load(const std::string& path, OIIO::ImageBuf& buf, DiffReport& report) {
  buf.reset(path);
  if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
    report.verdict = DiffVerdict::Unreadable;
    std::string e = buf.geterror();
    report.message = "cannot read '" + path + "'" + (e.empty() ? "" : ": " + e);
    return false;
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
      report.message = "'" + path + "' has no channel '" + n + "'";
      return false;
    }
    order.push_back(c);
  }
  OIIO::ImageBuf picked = OIIO::ImageBufAlgo::channels(buf, static_cast<int>(order.size()), order, {}, names);
  buf = std::move(picked);
  return true;
}

/// Values that are NaN or infinite in one image where the other holds something else
/// (compare() skips them: |NaN - x| > t is false). Equal infinities match.
std::uint64_t nonFiniteMismatches(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b) {
  const auto sa = OIIO::ImageBufAlgo::computePixelStats(a);
  const auto sb = OIIO::ImageBufAlgo::computePixelStats(b);
  bool any = false;
  for (size_t c = 0; c < sa.nancount.size(); ++c)
    any |= sa.nancount[c] || sa.infcount[c] || sb.nancount[c] || sb.infcount[c];
  if (!any) return 0;
  // No ImageBufAlgo compares positions of non-finite values: walk the pixels.
  std::uint64_t count = 0;
  const int nc = a.nchannels();
  OIIO::ImageBuf::ConstIterator<float> ia(a), ib(b);
  for (; !ia.done() && !ib.done(); ++ia, ++ib)
    for (int c = 0; c < nc; ++c) {
      const float x = ia[c], y = ib[c];
      if (std::isfinite(x) && std::isfinite(y)) continue;
      if (std::isinf(x) && std::isinf(y) && x == y) continue;
      ++count;
    }
  return count;
}


DiffReport diffWithOiio(const std::string& pathA, const std::string& pathB, const DiffOptions& o) {
  DiffReport r;
  OIIO::ImageBuf a, b;
  if (!load(pathA, a, r) || !load(pathB, b, r)) return r;
  const OIIO::ImageSpec &sa = a.spec(), &sb = b.spec();
  if (sa.width != sb.width || sa.height != sb.height) {
    r.verdict = DiffVerdict::Mismatch;
    r.message = "sizes differ: " + std::to_string(sa.width) + "x" + std::to_string(sa.height) + " vs " +
                std::to_string(sb.width) + "x" + std::to_string(sb.height);
    return r;
  }
  if (!o.channels.empty()) {
    if (!selectChannels(a, o.channels, pathA, r) || !selectChannels(b, o.channels, pathB, r)) return r;
  } else if (sa.channelnames != sb.channelnames) {
    std::string na, nb;
    for (const auto& n : sa.channelnames) na += (na.empty() ? "" : ",") + n;
    for (const auto& n : sb.channelnames) nb += (nb.empty() ? "" : ",") + n;
    r.verdict = DiffVerdict::Mismatch;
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
  r.nonFiniteMismatches = nonFiniteMismatches(a, b);

  const double n = static_cast<double>(r.pixels);
  if (r.nonFiniteMismatches > 0 || static_cast<double>(r.failPixels) > o.failPercent / 100 * n || r.maxError > o.hardFail)
    r.verdict = DiffVerdict::Fail;
  else if (static_cast<double>(r.warnPixels) > o.warnPercent / 100 * n || r.maxError > o.hardWarn)
    r.verdict = DiffVerdict::Warn;

  if (!o.diffImage.empty()) {
    OIIO::ImageBuf d = OIIO::ImageBufAlgo::absdiff(a, b);
    if (o.diffScale != 1) d = OIIO::ImageBufAlgo::mul(d, static_cast<float>(o.diffScale));
    d.specmod().extra_attribs.clear();
    d.specmod().attribute("DateTime", "2000:01:01 00:00:00");
    try {
      writeAtomically(o.diffImage, [&](const std::string& tmp) {
        if (!d.write(tmp, OIIO::TypeUnknown, std::filesystem::path(o.diffImage).extension().string().substr(1)))
          throw RenderError(d.geterror());
      });
    } catch (const std::exception& e) {
      r.diffImageError = e.what();  // the verdict stands; the caller reports this beside it
    }
  }
  return r;
}

modules::ModuleStatus readImageEntry(const std::string& path, ImageData& out) {
  return modules::guarded([&] { out = readImageWithOiio(path); });
}

modules::ModuleStatus diffImagesEntry(const std::string& a, const std::string& b, const DiffOptions& o, DiffReport& out) {
  return modules::guarded([&] { out = diffWithOiio(a, b, o); });
}

const image_module::Api kApi = {modules::headerFor<image_module::Api>(image_module::kAbiVersion), sizeof(ImageData),
                                sizeof(DiffOptions), sizeof(DiffReport), &readImageEntry, &diffImagesEntry};

}  // namespace

}  // namespace spindle

SPINDLE_MODULE_ENTRY const spindle::modules::ModuleHeader* spindle_image_module() { return &spindle::kApi.header; }
