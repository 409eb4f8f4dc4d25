// `spindle diff A B`: idiff's comparison and exit codes, for single images or, with
// --frames, for two sequences frame by frame.
#include <cmath>
#include <cstdio>
#include <limits>

#include "cli/commands.h"
#include "support/json.h"
#include "spindle/error.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/image/image_diff.h"
#include "spindle/sequence/output_path.h"

namespace spindle::cli {

namespace {

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    if (comma == std::string::npos) comma = s.size();
    if (comma > start) out.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void printText(const std::string& a, const std::string& b, const DiffReport& r, const DiffOptions& o) {
  std::printf("Comparing \"%s\" and \"%s\"\n", a.c_str(), b.c_str());
  if (r.verdict == DiffVerdict::Mismatch || r.verdict == DiffVerdict::Unreadable) {
    std::printf("  %s\n%s\n", r.message.c_str(), verdictName(r.verdict));
    return;
  }
  if (r.maxError > 0 || r.nonFiniteMismatches > 0) {
    std::printf("  Mean error = %s\n  RMS error = %s\n  Peak SNR = %s\n", fmt(r.meanError).c_str(), fmt(r.rmsError).c_str(),
                fmt(r.psnr).c_str());
    std::string va, vb;
    for (size_t i = 0; i < r.maxValuesA.size(); ++i) {
      va += (i ? ", " : "") + fmt(r.maxValuesA[i]);
      vb += (i ? ", " : "") + fmt(r.maxValuesB[i]);
    }
    std::printf("  Max error  = %s @ (%d, %d, %s)  values are %s vs %s\n", fmt(r.maxError).c_str(), r.maxX, r.maxY,
                r.maxChannel.c_str(), va.c_str(), vb.c_str());
    const double n = static_cast<double>(r.pixels);
    std::printf("  %llu pixels (%s%%) over %s (warn)\n", static_cast<unsigned long long>(r.warnPixels),
                fmt(100.0 * static_cast<double>(r.warnPixels) / n).c_str(), fmt(o.warn).c_str());
    std::printf("  %llu pixels (%s%%) over %s (fail)\n", static_cast<unsigned long long>(r.failPixels),
                fmt(100.0 * static_cast<double>(r.failPixels) / n).c_str(), fmt(o.fail).c_str());
    if (r.nonFiniteMismatches)
      std::printf("  %llu values are NaN or infinite in one image only\n", static_cast<unsigned long long>(r.nonFiniteMismatches));
  }
  std::printf("%s\n", verdictName(r.verdict));
}

std::string reportJson(const std::string& a, const std::string& b, const DiffReport& r, int frame) {
  std::string s = "{";
  if (frame != std::numeric_limits<int>::min()) s += "\"frame\": " + std::to_string(frame) + ", ";
  s += "\"a\": " + json::string(a) + ", \"b\": " + json::string(b) + ", \"verdict\": " + json::string(verdictName(r.verdict)) +
       ", \"exit_code\": " + std::to_string(static_cast<int>(r.verdict));
  if (!r.message.empty()) s += ", \"message\": " + json::string(r.message);
  if (r.verdict != DiffVerdict::Mismatch && r.verdict != DiffVerdict::Unreadable) {
    const double xy[2] = {static_cast<double>(r.maxX), static_cast<double>(r.maxY)};
    s += ", \"width\": " + std::to_string(r.width) + ", \"height\": " + std::to_string(r.height) +
         ", \"mean_error\": " + json::number(r.meanError) + ", \"rms_error\": " + json::number(r.rmsError) +
         ", \"psnr\": " + json::number(r.psnr) + ", \"max_error\": " + json::number(r.maxError) +
         ", \"max_pixel\": " + json::array(xy, 2) + ", \"max_channel\": " + json::string(r.maxChannel) +
         ", \"pixels\": " + std::to_string(r.pixels) + ", \"warn_pixels\": " + std::to_string(r.warnPixels) +
         ", \"fail_pixels\": " + std::to_string(r.failPixels) + ", \"nonfinite_mismatches\": " + std::to_string(r.nonFiniteMismatches);
  }
  return s + "}";
}

}  // namespace

namespace {
int diff(const DiffArgs& a);
}  // namespace

int runDiff(const DiffArgs& a) {
  try {
    return diff(a);
  } catch (const ModuleError& e) {
    // A broken installation, not a missing image (4): a check job must tell them apart.
    printError(e.what());
    return kExitUnavailable;
  } catch (const UsageError& e) {
    // 0-3 are verdicts: no comparison was made.
    printError(e.what());
    return static_cast<int>(DiffVerdict::Unreadable);
  }
}

namespace {

int diff(const DiffArgs& a) {
  DiffOptions o;
  o.fail = a.fail;
  o.failRelative = a.failRelative;
  o.failPercent = a.failPercent;
  o.hardFail = a.hardFail >= 0 ? a.hardFail : std::numeric_limits<double>::infinity();
  o.warn = a.warn;
  o.warnRelative = a.warnRelative;
  o.warnPercent = a.warnPercent;
  o.hardWarn = a.hardWarn >= 0 ? a.hardWarn : std::numeric_limits<double>::infinity();
  o.channels = splitList(a.channels);
  o.diffScale = a.scale;
  for (double v : {a.fail, a.failRelative, a.failPercent, a.warn, a.warnRelative, a.warnPercent})
    if (!(v >= 0) || !std::isfinite(v)) throw UsageError("diff thresholds must be finite and >= 0");
  if (a.scale != 1 && a.diffImage.empty()) throw UsageError("--scale is the diff image's: give --diff-image OUT with it");

  const bool sequence = a.frames.has_value();
  if (!sequence && (hasFramePlaceholder(a.a) || hasFramePlaceholder(a.b)))
    throw UsageError("'#' in a diff path names a sequence: give --frames");
  if (sequence && (!hasFramePlaceholder(a.a) || !hasFramePlaceholder(a.b)))
    throw UsageError("--frames compares sequences: both paths need a run of '#' (e.g. 'out/f_####.exr')");
  if (!sequence) {
    o.diffImage = a.diffImage;
    const DiffReport r = diffImages(a.a, a.b, o);
    if (a.json) std::printf("%s\n", reportJson(a.a, a.b, r, std::numeric_limits<int>::min()).c_str());
    else printText(a.a, a.b, r, o);
    std::fflush(stdout);
    if (!r.diffImageError.empty()) {
      printError("--diff-image: " + r.diffImageError);  // the verdict above stands; the output asked for is missing
      return static_cast<int>(DiffVerdict::Unreadable);
    }
    return static_cast<int>(r.verdict);
  }

  const std::vector<int> frames = parseFrameSpec(*a.frames);
  bool outputFailed = false;
  int worst = 0;
  int counts[5] = {};
  double maxError = 0;
  for (int f : frames) {
    const std::string pa = expandOutputPattern(a.a, f), pb = expandOutputPattern(a.b, f);
    o.diffImage = a.diffImage.empty() ? "" : expandOutputPattern(a.diffImage, f);
    const DiffReport r = diffImages(pa, pb, o);
    const int code = static_cast<int>(r.verdict);
    worst = std::max(worst, code);
    counts[code]++;
    maxError = std::max(maxError, r.maxError);
    if (a.json) std::printf("%s\n", reportJson(pa, pb, r, f).c_str());
    else if (r.verdict == DiffVerdict::Pass) std::printf("frame %d: PASS\n", f);
    else {
      std::printf("frame %d: ", f);
      printText(pa, pb, r, o);
    }
    std::fflush(stdout);
    if (!r.diffImageError.empty()) printError("frame " + std::to_string(f) + ": --diff-image: " + r.diffImageError), outputFailed = true;
  }
  if (a.json)
    std::printf("{\"summary\": true, \"frames\": %zu, \"pass\": %d, \"warn\": %d, \"fail\": %d, \"mismatch\": %d, \"unreadable\": %d, \"max_error\": %s, \"verdict\": %s, \"exit_code\": %d}\n",
                frames.size(), counts[0], counts[1], counts[2], counts[3], counts[4], json::number(maxError).c_str(),
                json::string(verdictName(static_cast<DiffVerdict>(worst))).c_str(), worst);
  else
    std::printf("%zu frames: %d pass, %d warn, %d fail, %d mismatch, %d unreadable; max error %s\n%s\n", frames.size(), counts[0],
                counts[1], counts[2], counts[3], counts[4], fmt(maxError).c_str(), verdictName(static_cast<DiffVerdict>(worst)));
  return outputFailed ? static_cast<int>(DiffVerdict::Unreadable) : worst;
}

}  // namespace

}  // namespace spindle::cli
