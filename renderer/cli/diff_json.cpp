// `spindle diff --json` and the report's report.json: one document per run.
#include <algorithm>

#include "cli/diff_results.h"
#include "support/json.h"

namespace spindle::cli {

int DiffRun::worst() const {
  int w = 0;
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

}  // namespace

std::string thresholdsJson(const DiffOptions& o) {
  return "{\"fail\": " + json::number(o.fail) + ", \"failrelative\": " + json::number(o.failRelative) +
         ", \"failpercent\": " + json::number(o.failPercent) + ", \"hardfail\": " + json::number(o.hardFail) +
         ", \"warn\": " + json::number(o.warn) + ", \"warnrelative\": " + json::number(o.warnRelative) +
         ", \"warnpercent\": " + json::number(o.warnPercent) + ", \"hardwarn\": " + json::number(o.hardWarn) +
         ", \"allowfailures\": " + std::to_string(o.allowFailures) + ", \"nan_match\": " + (o.nanMatch ? "true" : "false") +
         ", \"perceptual\": " + (o.perceptual ? "true" : "false") + "}";
}

std::string entryJson(const DiffEntry& e) {
  const DiffReport& r = e.report;
  std::string s = "{";
  if (e.frame != kNoFrame) s += "\"frame\": " + std::to_string(e.frame) + ", ";
  s += "\"a\": " + json::string(e.a) + ", \"b\": " + json::string(e.b) + ", \"verdict\": " + json::string(verdictName(r.verdict)) +
       ", \"exit_code\": " + std::to_string(static_cast<int>(r.verdict));
  if (!r.message.empty()) s += ", \"message\": " + json::string(r.message);
  if (r.verdict == DiffVerdict::Mismatch || r.verdict == DiffVerdict::Unreadable) return s + "}";
  const double xy[2] = {static_cast<double>(r.maxX), static_cast<double>(r.maxY)};
  s += ", \"width\": " + std::to_string(r.width) + ", \"height\": " + std::to_string(r.height) + ", \"channels\": " + strings(r.channels) +
       ", \"mean_error\": " + json::number(r.meanError) + ", \"rms_error\": " + json::number(r.rmsError) +
       ", \"psnr\": " + json::number(r.psnr) + ", \"p95_error\": " + json::number(r.p95Error) +
       ", \"max_error\": " + json::number(r.maxError) + ", \"max_pixel\": " + json::array(xy, 2) +
       ", \"max_channel\": " + json::string(r.maxChannel) + ", \"max_values_a\": " + floats(r.maxValuesA) +
       ", \"max_values_b\": " + floats(r.maxValuesB) + ", \"pixels\": " + std::to_string(r.pixels) +
       ", \"warn_pixels\": " + std::to_string(r.warnPixels) + ", \"fail_pixels\": " + std::to_string(r.failPixels);
  if (r.hasColour)
    s += ", \"colour\": {\"mean_error\": " + json::number(r.colourMeanError) + ", \"max_error\": " + json::number(r.colourMaxError) + "}";
  if (r.hasAlpha)
    s += ", \"alpha\": {\"mean_error\": " + json::number(r.alphaMeanError) + ", \"max_error\": " + json::number(r.alphaMaxError) + "}";
  auto place = [](const DiffReport::Place& p) {
    return p.found() ? "{\"x\": " + std::to_string(p.x) + ", \"y\": " + std::to_string(p.y) + ", \"channel\": " + json::string(p.channel) + "}"
                     : std::string("null");
  };
  s += ", \"nonfinite_mismatches\": " + std::to_string(r.nonFiniteMismatches) +
       ", \"nonfinite_matches\": " + std::to_string(r.nonFiniteMatches) + ", \"first_nonfinite\": " + place(r.firstNonFinite) +
       ", \"first_nonfinite_mismatch\": " + place(r.firstNonFiniteMismatch) + ", \"first_nonfinite_match\": " + place(r.firstNonFiniteMatch);
  s += ", \"perceptual_failures\": " + std::to_string(r.perceptualFailures);
  s += ", \"conversion\": " + (r.conversion.empty() ? std::string("null") : json::string(r.conversion));
  if (!r.diffImageError.empty()) s += ", \"diff_image_error\": " + json::string(r.diffImageError);
  if (!r.reportImagesError.empty()) s += ", \"report_error\": " + json::string(r.reportImagesError);
  return s + "}";
}

std::string runJson(const DiffRun& run) {
  if (!run.sequence()) {
    std::string s = entryJson(run.entries.at(0));
    s.pop_back();
    return s + ", \"thresholds\": " + thresholdsJson(run.options) + "}";
  }
  std::vector<int> failing, warning;
  for (const auto& e : run.entries) {
    if (e.report.verdict == DiffVerdict::Warn) warning.push_back(e.frame);
    else if (e.report.verdict != DiffVerdict::Pass) failing.push_back(e.frame);
  }
  std::string s = "{\"a\": " + json::string(run.a) + ", \"b\": " + json::string(run.b) + ", \"frames_spec\": " + json::string(run.frames) +
                  ", \"channels\": " + (run.channels.empty() ? std::string("null") : strings(run.channels)) +
                  ", \"thresholds\": " + thresholdsJson(run.options) + ",\n \"summary\": {\"frames\": " + std::to_string(run.entries.size()) +
                  ", \"pass\": " + std::to_string(run.count(DiffVerdict::Pass)) + ", \"warn\": " + std::to_string(run.count(DiffVerdict::Warn)) +
                  ", \"fail\": " + std::to_string(run.count(DiffVerdict::Fail)) +
                  ", \"mismatch\": " + std::to_string(run.count(DiffVerdict::Mismatch)) +
                  ", \"unreadable\": " + std::to_string(run.count(DiffVerdict::Unreadable)) +
                  ", \"max_error\": " + json::number(run.maxError()) + ", \"failing_frames\": " + ints(failing) +
                  ", \"warning_frames\": " + ints(warning) + ", \"verdict\": " + json::string(verdictName(static_cast<DiffVerdict>(run.worst()))) +
                  ", \"exit_code\": " + std::to_string(run.worst()) + "},\n \"frames\": [";
  for (size_t i = 0; i < run.entries.size(); ++i) s += std::string(i ? ",\n  " : "\n  ") + entryJson(run.entries[i]);
  return s + "\n]}";
}

}  // namespace spindle::cli
