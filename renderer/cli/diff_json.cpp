// `spindle diff --json`, `spindle suite --json` and the reports' report.json.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli/diff_results.h"
#include "cli/diff_thresholds.h"
#include "support/json.h"

namespace spindle::cli {

int DiffRun::worst() const {
  int w = error.empty() ? 0 : static_cast<int>(DiffVerdict::Unreadable);
  for (const auto& e : entries) w = std::max(w, static_cast<int>(e.report.verdict));
  return w;
}

int DiffRun::count(DiffVerdict v) const {
  return static_cast<int>(std::count_if(entries.begin(), entries.end(), [&](const DiffEntry& e) { return e.report.verdict == v; }));
}

double DiffRun::maxError() const {
  double m = 0;
  for (const auto& e : entries) m = std::max(m, e.report.maxError);
  return m;
}

DiffEntry missingEntry(int frame, const std::string& a, const std::string& b, bool referenceMissing, const std::string& message) {
  DiffEntry e;
  e.frame = frame;
  e.a = a;
  e.b = b;
  e.report.verdict = DiffVerdict::Fail;
  e.report.reason = {referenceMissing ? "no reference" : "no frame"};
  e.report.reasons = {e.report.reason};
  e.report.message = !message.empty()   ? message
                     : referenceMissing ? "no reference: no such file '" + a + "' for the frame '" + b + "'"
                                        : "no frame: no such file '" + b + "' for the reference '" + a + "'";
  return e;
}

namespace {

std::string strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json::string(v[i]);
  return s + "]";
}

std::string floats(const std::vector<float>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json::number(v[i]);
  return s + "]";
}

std::string ints(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

std::string nullOr(bool have, const std::string& value) { return have ? value : std::string("null"); }

}  // namespace

std::string reasonJson(const DiffReport::Reason& r) {
  if (r.criterion.empty()) return "null";
  return "{\"criterion\": " + json::string(r.criterion) + ", \"value\": " + json::number(r.value) + ", \"limit\": " + json::number(r.limit) + "}";
}

std::string reasonText(const DiffReport::Reason& r) {
  if (r.criterion.empty()) return "";
  auto g = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return std::string(buf);
  };
  if (std::isnan(r.value)) return r.criterion;
  const bool below = r.criterion == "min_psnr" || r.criterion == "warn_psnr" || r.criterion == "ztest" || r.criterion == "ztest_outlier";
  const bool percent = r.criterion.find("percent") != std::string::npos || r.criterion == "perceptual";
  std::string what = r.criterion == "ztest"           ? "ztest: bias p = " + g(r.value) + " < alpha " + g(r.limit)
                     : r.criterion == "ztest_outlier" ? "ztest: an outlier, p = " + g(r.value) + " < " + g(r.limit) + " (Šidák)"
                     : r.criterion == "nonfinite"     ? "nonfinite: " + g(r.value) + " NaN or infinite values where the other image differs"
                     : r.criterion == "nan_match"     ? "nan_match: " + g(r.value) + " NaN values in both (not matched)"
                                                      : r.criterion + " " + g(r.value) + (percent ? "%" : "") + (below ? " < " : " > ") + g(r.limit) +
                                                        (percent ? "%" : "");
  return what;
}

std::string entryJson(const DiffEntry& e) {
  const DiffReport& r = e.report;
  const bool compared = r.verdict != DiffVerdict::Mismatch && r.verdict != DiffVerdict::Unreadable && r.pixels > 0;
  std::string s = "{\"frame\": " + (e.frame != kNoFrame ? std::to_string(e.frame) : std::string("null"));
  s += ", \"a\": " + json::string(e.a) + ", \"b\": " + json::string(e.b) + ", \"verdict\": " + json::string(verdictName(r.verdict)) +
       ", \"exit_code\": " + std::to_string(static_cast<int>(r.verdict)) +
       ", \"message\": " + nullOr(!r.message.empty(), json::string(r.message)) + ", \"reason\": " + reasonJson(r.reason);
  std::string reasons = "[";
  for (size_t i = 0; i < r.reasons.size(); ++i) reasons += (i ? ", " : "") + reasonJson(r.reasons[i]);
  s += ", \"reasons\": " + reasons + "]";
  const double xy[2] = {static_cast<double>(r.maxX), static_cast<double>(r.maxY)};
  auto place = [](const DiffReport::Place& p) {
    return p.found() ? "{\"x\": " + std::to_string(p.x) + ", \"y\": " + std::to_string(p.y) + ", \"channel\": " + json::string(p.channel) + "}"
                     : std::string("null");
  };
  s += ", \"width\": " + nullOr(compared, std::to_string(r.width)) + ", \"height\": " + nullOr(compared, std::to_string(r.height)) +
       ", \"channels\": " + nullOr(compared, strings(r.channels)) + ", \"mean_error\": " + nullOr(compared, json::number(r.meanError)) +
       ", \"rms_error\": " + nullOr(compared, json::number(r.rmsError)) + ", \"psnr\": " + nullOr(compared, json::number(r.psnr)) +
       ", \"p95_error\": " + nullOr(compared, json::number(r.p95Error)) + ", \"max_error\": " + nullOr(compared, json::number(r.maxError)) +
       ", \"max_pixel\": " + nullOr(compared, json::array(xy, 2)) + ", \"max_channel\": " + nullOr(compared, json::string(r.maxChannel)) +
       ", \"max_values_a\": " + nullOr(compared, floats(r.maxValuesA)) + ", \"max_values_b\": " + nullOr(compared, floats(r.maxValuesB)) +
       ", \"pixels\": " + nullOr(compared, std::to_string(r.pixels)) + ", \"warn_pixels\": " + nullOr(compared, std::to_string(r.warnPixels)) +
       ", \"fail_pixels\": " + nullOr(compared, std::to_string(r.failPixels));
  s += ", \"colour\": " + nullOr(compared && r.hasColour, "{\"mean_error\": " + json::number(r.colourMeanError) +
                                                              ", \"max_error\": " + json::number(r.colourMaxError) + "}");
  s += ", \"alpha\": " + nullOr(compared && r.hasAlpha, "{\"mean_error\": " + json::number(r.alphaMeanError) +
                                                            ", \"max_error\": " + json::number(r.alphaMaxError) + "}");
  s += ", \"nonfinite_mismatches\": " + nullOr(compared, std::to_string(r.nonFiniteMismatches)) +
       ", \"nonfinite_matches\": " + nullOr(compared, std::to_string(r.nonFiniteMatches)) +
       ", \"inf_matches\": " + nullOr(compared, std::to_string(r.infMatches)) +
       ", \"nan_failures\": " + nullOr(compared, std::to_string(r.nanFailures)) +
       ", \"first_nonfinite\": " + place(r.firstNonFinite) + ", \"first_nonfinite_mismatch\": " + place(r.firstNonFiniteMismatch) +
       ", \"first_nonfinite_match\": " + place(r.firstNonFiniteMatch);
  s += ", \"perceptual_failures\": " + nullOr(compared, std::to_string(r.perceptualFailures));
  s += ", \"image\": " + nullOr(compared && r.imageMeasured,
                                "{\"mean_error\": " + json::number(r.imageMeanError) + ", \"rms_error\": " + json::number(r.imageRmsError) +
                                    ", \"psnr\": " + json::number(r.imagePsnr) + ", \"bias\": " + json::number(r.imageBias) +
                                    ", \"width\": " + std::to_string(r.filteredWidth) + ", \"height\": " + std::to_string(r.filteredHeight) + "}");
  const double worst[2] = {static_cast<double>(r.ztestWorstX), static_cast<double>(r.ztestWorstY)};
  s += ", \"ztest\": " + nullOr(compared && r.ztestMade,
                                "{\"bias\": " + json::number(r.ztestBias) + ", \"bias_p\": " + json::number(r.ztestBiasP) +
                                    ", \"outliers\": " + std::to_string(r.ztestOutliers) + ", \"outlier_level\": " + json::number(r.ztestOutlierLevel) +
                                    ", \"smallest_p\": " + json::number(r.ztestSmallestP) + ", \"smallest_p_at\": " +
                                    (r.ztestWorstX >= 0 ? json::array(worst, 2) : std::string("null")) + ", \"smallest_p_channel\": " +
                                    (r.ztestWorstX >= 0 ? json::string(r.ztestWorstChannel) : std::string("null")) +
                                    ", \"values\": " + std::to_string(r.ztestValues) + "}");
  s += ", \"conversion\": " + nullOr(!r.conversion.empty(), json::string(r.conversion));
  s += ", \"diff_image_error\": " + nullOr(!r.diffImageError.empty(), json::string(r.diffImageError));
  s += ", \"report_error\": " + nullOr(!r.reportImagesError.empty(), json::string(r.reportImagesError));
  return s + "}";
}

std::string summaryJson(const DiffRun& run) {
  std::vector<int> failing, warning;
  for (const auto& e : run.entries) {
    if (e.report.verdict == DiffVerdict::Warn) warning.push_back(e.frame);
    else if (e.report.verdict != DiffVerdict::Pass) failing.push_back(e.frame);
  }
  return "{\"frames\": " + std::to_string(run.entries.size()) + ", \"pass\": " + std::to_string(run.count(DiffVerdict::Pass)) +
         ", \"warn\": " + std::to_string(run.count(DiffVerdict::Warn)) + ", \"fail\": " + std::to_string(run.count(DiffVerdict::Fail)) +
         ", \"mismatch\": " + std::to_string(run.count(DiffVerdict::Mismatch)) +
         ", \"unreadable\": " + std::to_string(run.count(DiffVerdict::Unreadable)) + ", \"max_error\": " + json::number(run.maxError()) +
         ", \"failing_frames\": " + ints(failing) + ", \"warning_frames\": " + ints(warning) +
         ", \"error\": " + nullOr(!run.error.empty(), json::string(run.error)) +
         ", \"verdict\": " + json::string(verdictName(static_cast<DiffVerdict>(run.worst()))) + ", \"exit_code\": " + std::to_string(run.worst()) + "}";
}

std::string runJson(const DiffRun& run) {
  if (!run.sequence() && run.entries.size() == 1 && run.name.empty()) {
    std::string s = entryJson(run.entries.at(0));
    s.pop_back();
    return s + ", \"thresholds\": " + thresholdsJson(run.options) + "}";
  }
  std::string s = "{\"a\": " + json::string(run.a) + ", \"b\": " + json::string(run.b) + ", \"frames_spec\": " + json::string(run.frames) +
                  ", \"channels\": " + (run.channels.empty() ? std::string("null") : strings(run.channels)) +
                  ", \"thresholds\": " + thresholdsJson(run.options) + ",\n \"summary\": " + summaryJson(run) + ",\n \"frames\": [";
  for (size_t i = 0; i < run.entries.size(); ++i) s += std::string(i ? ",\n  " : "\n  ") + entryJson(run.entries[i]);
  return s + "\n]}";
}

}  // namespace spindle::cli
