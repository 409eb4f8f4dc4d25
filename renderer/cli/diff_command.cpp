// `spindle diff A B`: idiff's comparison and exit codes, for single images or, with
// --frames, for two sequences frame by frame; a text report, one JSON document, and an
// HTML report for people (diff_report.h).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "cli/commands.h"
#include "cli/diff_report.h"
#include "cli/diff_results.h"
#include "support/json.h"
#include "spindle/error.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/image/image_diff.h"
#include "spindle/scene/passes.h"
#include "spindle/sequence/output_path.h"

namespace spindle::cli {

namespace {

/// Where a channel of Spindle's passes holds a non-finite value by design (the passes
/// table's value where no surface is, such as depth's +inf), why: " (a depth pass holds
/// +inf where no surface is)"; else "".
std::string nonFiniteByDesign(const std::string& channel) {
  for (const PassInfo& info : kPasses)
    for (int c = 0; c < info.components; ++c)
      if (info.channels[static_cast<size_t>(c)] == channel && !std::isfinite(info.none))
        return " (a " + std::string(info.key) + " pass holds " + (info.none > 0 ? "+inf" : "-inf") + " where no surface is)";
  return "";
}

/// A comma list, each name trimmed of spaces ("R, G" is R and G).
std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    if (comma == std::string::npos) comma = s.size();
    std::string item = s.substr(start, comma - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
    start = comma + 1;
  }
  return out;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string at(int x, int y, const std::string& c) { return "(" + std::to_string(x) + ", " + std::to_string(y) + ", " + c + ")"; }

void printText(const DiffEntry& e, const DiffOptions& o) {
  const DiffReport& r = e.report;
  if (e.frame != kNoFrame) std::printf("frame %d: ", e.frame);
  std::printf("Comparing \"%s\" and \"%s\"\n", e.a.c_str(), e.b.c_str());
  // A sequence's frame ends with "frame N: VERDICT", as it did when passing frames printed
  // only that line.
  const std::string verdict = (e.frame != kNoFrame ? "frame " + std::to_string(e.frame) + ": " : std::string()) + verdictName(r.verdict);
  if (r.verdict == DiffVerdict::Mismatch || r.verdict == DiffVerdict::Unreadable) {
    std::printf("  %s\n%s\n", r.message.c_str(), verdict.c_str());
    return;
  }
  if (!r.conversion.empty()) std::printf("  note: %s\n", r.conversion.c_str());
  std::printf("  Mean error = %s\n  RMS error = %s\n  Peak SNR = %s\n", fmt(r.meanError).c_str(), fmt(r.rmsError).c_str(), fmt(r.psnr).c_str());
  std::string va, vb;
  for (size_t i = 0; i < r.maxValuesA.size(); ++i) {
    va += (i ? ", " : "") + fmt(r.maxValuesA[i]);
    vb += (i ? ", " : "") + fmt(r.maxValuesB[i]);
  }
  if (r.maxError > 0)
    std::printf("  Max error  = %s @ (%d, %d, %s)  values are %s vs %s\n", fmt(r.maxError).c_str(), r.maxX, r.maxY,
                r.maxChannel.c_str(), va.c_str(), vb.c_str());
  else
    std::printf("  Max error  = 0 (the compared values are identical)\n");
  std::printf("  95th percentile error = %s\n", fmt(r.p95Error).c_str());
  const double n = static_cast<double>(r.pixels);
  std::printf("  %llu pixels (%s%%) over %s (warn)\n", static_cast<unsigned long long>(r.warnPixels),
              fmt(100.0 * static_cast<double>(r.warnPixels) / n).c_str(), fmt(o.warn).c_str());
  std::printf("  %llu pixels (%s%%) over %s (fail)\n", static_cast<unsigned long long>(r.failPixels),
              fmt(100.0 * static_cast<double>(r.failPixels) / n).c_str(), fmt(o.fail).c_str());
  if (r.failPixels > 0 && r.failPixels <= o.allowFailures)
    std::printf("  %llu failing pixels allowed (--allowfailures %llu)\n", static_cast<unsigned long long>(r.failPixels),
                static_cast<unsigned long long>(o.allowFailures));
  if (o.perceptual)
    std::printf("  %llu pixels (%s%%) failed the perceptual test\n", static_cast<unsigned long long>(r.perceptualFailures),
                fmt(100.0 * static_cast<double>(r.perceptualFailures) / n).c_str());
  const auto& mis = r.firstNonFiniteMismatch;
  const auto& same = r.firstNonFiniteMatch;
  if (r.nonFiniteMismatches)
    std::printf("  %llu values are NaN or infinite in one image only, or another infinity (first at %s)\n",
                static_cast<unsigned long long>(r.nonFiniteMismatches), at(mis.x, mis.y, mis.channel).c_str());
  if (r.nonFiniteMatches)
    std::printf("  %llu values are NaN or infinite at the same place in both images (first at %s)%s\n",
                static_cast<unsigned long long>(r.nonFiniteMatches), at(same.x, same.y, same.channel).c_str(),
                (o.nanMatch ? std::string(": matched (--nan-match)") : ": a failure unless --nan-match" + nonFiniteByDesign(same.channel)).c_str());
  if (r.nonFiniteMismatches || r.nonFiniteMatches) std::printf("  (mean, RMS and PSNR are of the finite values)\n");
  std::printf("%s\n", verdict.c_str());
}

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
    if (a.json) printDiffUsageJson(e.what());
    return static_cast<int>(DiffVerdict::Unreadable);
  }
}

void printDiffUsageJson(const std::string& message) {
  std::printf("{\"verdict\": \"UNREADABLE\", \"exit_code\": %d, \"message\": %s}\n", static_cast<int>(DiffVerdict::Unreadable),
              json::string(message).c_str());
  std::fflush(stdout);
}

namespace {

int diff(const DiffArgs& a) {
  DiffRun run;
  run.a = a.a;
  run.b = a.b;
  DiffOptions& o = run.options;
  o.fail = a.fail;
  o.failRelative = a.failRelative;
  o.failPercent = a.failPercent;
  o.hardFail = a.hardFail >= 0 ? a.hardFail : std::numeric_limits<double>::infinity();
  o.warn = a.warn;
  o.warnRelative = a.warnRelative;
  o.warnPercent = a.warnPercent;
  o.hardWarn = a.hardWarn >= 0 ? a.hardWarn : std::numeric_limits<double>::infinity();
  if (a.allowFailures < 0) throw UsageError("--allowfailures must be >= 0 (got " + std::to_string(a.allowFailures) + ")");
  o.allowFailures = static_cast<std::uint64_t>(a.allowFailures);
  o.nanMatch = a.nanMatch;
  o.perceptual = a.perceptual;
  if (a.channels) {
    o.channels = run.channels = splitList(*a.channels);
    if (o.channels.empty()) throw UsageError("--channels: no channel named in '" + *a.channels + "'");
    for (size_t i = 0; i < o.channels.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (o.channels[i] == o.channels[j]) throw UsageError("--channels: '" + o.channels[i] + "' is named twice");
  }
  o.diffScale = a.scale;
  if (!(a.scale > 0) || !std::isfinite(a.scale)) throw UsageError("--scale must be > 0 (the diff image is |A - B| times it)");
  for (double v : {a.fail, a.failRelative, a.failPercent, a.warn, a.warnRelative, a.warnPercent})
    if (!(v >= 0) || !std::isfinite(v)) throw UsageError("diff thresholds must be finite and >= 0");
  if (a.scale != 1 && a.diffImage.empty()) throw UsageError("--scale is the diff image's: give --diff-image OUT with it");

  const bool sequence = a.frames.has_value();
  if (!sequence && (hasFramePlaceholder(a.a) || hasFramePlaceholder(a.b)))
    throw UsageError("a frame token ('#' or %04d) in a diff path names a sequence: give --frames");
  if (sequence && (!hasFramePlaceholder(a.a) || !hasFramePlaceholder(a.b)))
    throw UsageError("--frames compares sequences: both paths need a run of '#' or a %04d (e.g. 'out/f_####.exr')");
  for (const std::string* path : {&a.a, &a.b, &a.diffImage})
    if (const std::string problem = framePatternProblem(*path); !problem.empty()) throw UsageError(problem);
  if (sequence && !a.diffImage.empty() && !hasFramePlaceholder(a.diffImage))
    throw UsageError("--diff-image: with --frames the path needs a run of '#' (or %04d) for the frame number (e.g. 'diff/d_####.png'): "
                     "one file would be overwritten by every frame");
  if (!sequence && hasFramePlaceholder(a.diffImage)) throw UsageError("--diff-image: a frame token ('#' or %04d) names a sequence: give --frames");
  if (!a.report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(a.report) / "images", ec);
    if (ec) throw UsageError("--report: cannot make the folder '" + a.report + "/images': " + ec.message());
  }

  std::vector<int> frames = {kNoFrame};
  if (sequence) run.frames = *a.frames, frames = parseFrameSpec(*a.frames);
  bool outputFailed = false;
  for (int f : frames) {
    DiffEntry e;
    e.frame = f;
    e.a = sequence ? expandOutputPattern(a.a, f) : a.a;
    e.b = sequence ? expandOutputPattern(a.b, f) : a.b;
    o.diffImage = a.diffImage.empty() ? "" : sequence ? expandOutputPattern(a.diffImage, f) : a.diffImage;
    if (!a.report.empty()) {
      e.images = sequence ? "images/f" + std::to_string(f) + "_" : "images/";
      o.reportImages = (std::filesystem::path(a.report) / e.images).string();
    }
    e.report = diffImages(e.a, e.b, o);
    if (!a.json) printText(e, o);
    std::fflush(stdout);
    if (e.report.verdict == DiffVerdict::Unreadable) printError((sequence ? "frame " + std::to_string(f) + ": " : std::string()) + e.report.message);
    const std::string where = sequence ? "frame " + std::to_string(f) + ": " : "";
    if (!e.report.diffImageError.empty()) printError(where + "--diff-image: " + e.report.diffImageError), outputFailed = true;
    if (!e.report.reportImagesError.empty()) printError(where + "--report: " + e.report.reportImagesError), outputFailed = true;
    run.entries.push_back(std::move(e));
  }
  o.diffImage.clear();
  o.reportImages.clear();
  if (a.json) std::printf("%s\n", runJson(run).c_str());
  else if (sequence)
    std::printf("%zu frames: %d pass, %d warn, %d fail, %d mismatch, %d unreadable; max error %s\n%s\n", run.entries.size(),
                run.count(DiffVerdict::Pass), run.count(DiffVerdict::Warn), run.count(DiffVerdict::Fail), run.count(DiffVerdict::Mismatch),
                run.count(DiffVerdict::Unreadable), fmt(run.maxError()).c_str(), verdictName(static_cast<DiffVerdict>(run.worst())));
  std::fflush(stdout);
  if (!a.report.empty()) {
    try {
      writeDiffReport(a.report, run);
      if (!a.json) std::printf("report: %s\n", (std::filesystem::path(a.report) / "index.html").c_str());
    } catch (const std::exception& e) {
      printError(std::string("--report: ") + e.what()), outputFailed = true;
    }
  }
  // The verdict above stands; an output asked for is missing: 4, as for an unreadable file.
  return outputFailed ? static_cast<int>(DiffVerdict::Unreadable) : run.worst();
}

}  // namespace

}  // namespace spindle::cli
