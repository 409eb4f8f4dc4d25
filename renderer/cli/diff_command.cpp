// `spindle diff A B`: idiff's comparison and exit codes, for single images or, with
// --frames, for two sequences frame by frame; a text report, one JSON document, and an
// HTML report for people (diff_report.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <filesystem>
#include <functional>
#include <limits>

#include "cli/commands.h"
#include "cli/ci_report.h"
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
  if (r.verdict == DiffVerdict::Mismatch || r.verdict == DiffVerdict::Unreadable || r.pixels == 0) {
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
  std::printf("  %llu pixels (%s%%) over %s (warn%s)\n", static_cast<unsigned long long>(r.warnPixels),
              fmt(100.0 * static_cast<double>(r.warnPixels) / n).c_str(), fmt(o.warn).c_str(), o.perPixelWarn ? "" : "; not a criterion here");
  std::printf("  %llu pixels (%s%%) over %s (fail%s)\n", static_cast<unsigned long long>(r.failPixels),
              fmt(100.0 * static_cast<double>(r.failPixels) / n).c_str(), fmt(o.fail).c_str(), o.perPixelFail ? "" : "; not a criterion here");
  if (r.imageMeasured)
    std::printf("  Image (colour%s, %dx%d): mean error %s, RMS %s, PSNR %s, bias %s%%\n",
                o.downsample > 1 ? (", " + std::to_string(o.downsample) + "x" + std::to_string(o.downsample) + " means").c_str()
                : o.blur > 0     ? (", blurred by " + fmt(o.blur)).c_str()
                                 : "",
                r.filteredWidth, r.filteredHeight, fmt(r.imageMeanError).c_str(), fmt(r.imageRmsError).c_str(), fmt(r.imagePsnr).c_str(),
                fmt(100 * r.imageBias).c_str());
  if (r.ztestMade)
    std::printf("  z-test at alpha %s: bias %s (p = %s), %llu of %llu values outliers (level %s; smallest p %s at (%d, %d, %s))\n",
                fmt(o.ztest).c_str(), fmt(r.ztestBias).c_str(), fmt(r.ztestBiasP).c_str(), static_cast<unsigned long long>(r.ztestOutliers),
                static_cast<unsigned long long>(r.ztestValues), fmt(r.ztestOutlierLevel).c_str(), fmt(r.ztestSmallestP).c_str(), r.ztestWorstX,
                r.ztestWorstY, r.ztestWorstChannel.c_str());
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
  if (r.infMatches)
    std::printf("  %llu values are the same infinity in both images: equal values%s\n", static_cast<unsigned long long>(r.infMatches),
                nonFiniteByDesign(same.channel).c_str());
  if (r.nonFiniteMatches > r.infMatches)
    std::printf("  %llu values are NaN in both images (first at %s)%s\n", static_cast<unsigned long long>(r.nonFiniteMatches - r.infMatches),
                at(same.x, same.y, same.channel).c_str(),
                r.nanFailures ? ": a failure unless --nan-match covers their channel" : ": matched (--nan-match)");
  if (r.nonFiniteMismatches || r.nonFiniteMatches) std::printf("  (mean, RMS and PSNR are of the finite values)\n");
  for (const DiffReport::Reason& why : r.reasons) std::printf("  %s: %s\n", &why == &r.reasons.front() ? "because" : "and", reasonText(why).c_str());
  std::printf("%s\n", verdict.c_str());
}

int diff(const DiffArgs& a);

}  // namespace

int withComparisonExitCodes(bool json, const std::function<int()>& command) {
  try {
    return command();
  } catch (const ModuleError& e) {
    // A broken installation, not a missing image (4): a check job must tell them apart.
    printError(e.what());
    return kExitUnavailable;
  } catch (const std::exception& e) {
    // 0-3 are verdicts: no comparison was made (bad arguments, no frames to compare).
    printError(e.what());
    if (json) printDiffUsageJson(e.what());
    return static_cast<int>(DiffVerdict::Unreadable);
  }
}

int runDiff(const DiffArgs& a) {
  return withComparisonExitCodes(a.json, [&] { return diff(a); });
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
  Thresholds t = a.thresholds;
  if (!a.nanMatch.empty()) {
    if (a.nanMatch == "*" || a.nanMatch == "true") t.nanMatchAll = true;
    else if (a.nanMatch != "false") {
      t.nanMatchChannels = splitList(a.nanMatch);
      if (t.nanMatchChannels.empty()) throw UsageError("--nan-match=CHANNELS: no channel named in '" + a.nanMatch + "'");
    }
  }
  run.options = diffOptions(t, false);
  DiffOptions& o = run.options;
  if (a.channels) {
    o.channels = run.channels = splitList(*a.channels);
    if (o.channels.empty()) throw UsageError("--channels: no channel named in '" + *a.channels + "'");
    for (size_t i = 0; i < o.channels.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (o.channels[i] == o.channels[j]) throw UsageError("--channels: '" + o.channels[i] + "' is named twice");
  }
  o.diffScale = a.scale;
  if (!(a.scale > 0) || !std::isfinite(a.scale)) throw UsageError("--scale must be > 0 (the diff image is |A - B| times it)");
  if (a.scale != 1 && a.diffImage.empty()) throw UsageError("--scale is the diff image's: give --diff-image OUT with it");
  if (!a.annotations.empty() && a.annotations != "github") throw UsageError("--annotations: expected 'github', got '" + a.annotations + "'");

  for (const std::string* path : {&a.a, &a.b, &a.diffImage})
    if (const std::string problem = framePatternProblem(*path); !problem.empty()) throw UsageError(problem);
  const bool tokenA = hasFramePlaceholder(a.a), tokenB = hasFramePlaceholder(a.b);
  const bool sequence = a.frames.has_value() || tokenA || tokenB;
  if (sequence && (!tokenA || !tokenB))
    throw UsageError(std::string(a.frames ? "--frames compares sequences" : "a frame token in one path names a sequence") +
                     ": both paths need a run of '#' or a %04d (e.g. 'out/f_####.exr')");
  if (sequence && !a.diffImage.empty() && !hasFramePlaceholder(a.diffImage))
    throw UsageError("--diff-image: for a sequence the path needs a run of '#' (or %04d) for the frame number (e.g. 'diff/d_####.png'): "
                     "one file would be overwritten by every frame");
  if (!sequence && hasFramePlaceholder(a.diffImage)) throw UsageError("--diff-image: a frame token ('#' or %04d) names a sequence: compare two");

  // Which frames: those asked for, else those on disk on either side (a frame on one side
  // only is a failure of its own: a missing or an extra frame).
  std::vector<int> frames = {kNoFrame};
  std::vector<int> onlyA, onlyB;
  if (a.frames) {
    run.frames = *a.frames;
    frames = parseFrameSpec(*a.frames);
  } else if (sequence) {
    run.frames = "found";
    const std::vector<int> inA = framesOnDisk(a.a), inB = framesOnDisk(a.b);
    frames.clear();
    std::set_union(inA.begin(), inA.end(), inB.begin(), inB.end(), std::back_inserter(frames));
    std::set_difference(inA.begin(), inA.end(), inB.begin(), inB.end(), std::back_inserter(onlyA));
    std::set_difference(inB.begin(), inB.end(), inA.begin(), inA.end(), std::back_inserter(onlyB));
    if (frames.empty()) throw InputError("no frames on disk match '" + a.a + "' or '" + a.b + "'");
  }
  bool outputFailed = false;
  std::string reportProblem;
  if (!a.report.empty()) reportProblem = prepareReportFolder(a.report);
  const bool report = !a.report.empty() && reportProblem.empty();
  if (!reportProblem.empty()) printError("--report: " + reportProblem + " (the comparison goes on without it)"), outputFailed = true;
  const bool thumbnails = frames.size() > kReportFullSizeFrames;
  for (int f : frames) {
    const std::string fa = sequence ? expandOutputPattern(a.a, f) : a.a, fb = sequence ? expandOutputPattern(a.b, f) : a.b;
    const std::string where = sequence ? "frame " + std::to_string(f) + ": " : "";
    const bool missingA = std::binary_search(onlyB.begin(), onlyB.end(), f), missingB = std::binary_search(onlyA.begin(), onlyA.end(), f);
    DiffEntry e;
    if (missingA || missingB) {
      e = missingEntry(f, fa, fb, missingA);
    } else {
      e.frame = f;
      e.a = fa;
      e.b = fb;
      o.diffImage = a.diffImage.empty() ? "" : sequence ? expandOutputPattern(a.diffImage, f) : a.diffImage;
      if (report) {
        e.images = sequence ? "images/f" + std::to_string(f) + "_" : "images/";
        e.thumbnails = thumbnails;
        o.reportImages = (std::filesystem::path(a.report) / e.images).string();
        o.reportThumbnail = thumbnails ? kReportThumbnail : 0;
      }
      e.report = diffImages(e.a, e.b, o);
    }
    if (!a.json) printText(e, o);
    std::fflush(stdout);
    if (e.report.verdict == DiffVerdict::Unreadable) printError(where + e.report.message);
    if (!e.report.diffImageError.empty()) printError(where + "--diff-image: " + e.report.diffImageError), outputFailed = true;
    if (!e.report.reportImagesError.empty()) printError(where + "--report: " + e.report.reportImagesError), outputFailed = true;
    run.entries.push_back(std::move(e));
  }
  o.diffImage.clear();
  o.reportImages.clear();
  o.reportThumbnail = 0;
  if (a.json) std::printf("%s\n", runJson(run).c_str());
  else if (sequence)
    std::printf("%zu frames: %d pass, %d warn, %d fail, %d mismatch, %d unreadable; max error %s\n%s\n", run.entries.size(),
                run.count(DiffVerdict::Pass), run.count(DiffVerdict::Warn), run.count(DiffVerdict::Fail), run.count(DiffVerdict::Mismatch),
                run.count(DiffVerdict::Unreadable), fmt(run.maxError()).c_str(), verdictName(static_cast<DiffVerdict>(run.worst())));
  std::fflush(stdout);
  const std::vector<const DiffRun*> runs = {&run};
  if (!a.annotations.empty()) printAnnotations(a.json ? stderr : stdout, runs);
  if (report) {
    try {
      writeDiffReport(a.report, runs, "Spindle diff", runJson(run));
      if (!a.json) std::printf("report: %s\n", (std::filesystem::path(a.report) / "index.html").c_str());
    } catch (const std::exception& e) {
      printError(std::string("--report: ") + e.what()), outputFailed = true;
    }
  }
  if (!a.junit.empty()) {
    try {
      writeJUnit(a.junit, "spindle diff", runs);
    } catch (const std::exception& e) {
      printError(std::string("--junit: ") + e.what()), outputFailed = true;
    }
  }
  // The verdict above stands; an output asked for is missing: 4, as for an unreadable file.
  return outputFailed ? static_cast<int>(DiffVerdict::Unreadable) : run.worst();
}

}  // namespace

}  // namespace spindle::cli
