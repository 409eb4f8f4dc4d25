#include "cli/diff_thresholds.h"

#include <cmath>
#include <limits>

#include "spindle/error.h"
#include "support/json.h"

namespace spindle::cli {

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

namespace {

struct ThresholdKey {
  const char* key;
  bool criterion;
};
constexpr ThresholdKey kThresholdKeys[] = {
    {"fail", true},       {"failrelative", true}, {"failpercent", true}, {"hardfail", true},   {"warn", true},
    {"warnrelative", true}, {"warnpercent", true}, {"hardwarn", true},   {"allowfailures", false}, {"nan_match", false},
    {"perceptual", true},  {"fail_mean", true},   {"warn_mean", true},   {"fail_rms", true},   {"warn_rms", true},
    {"min_psnr", true},    {"warn_psnr", true},   {"downsample", false}, {"blur", false},      {"ztest", true},
    {"same_format", false}};

}  // namespace

const std::vector<std::string>& thresholdKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const ThresholdKey& t : kThresholdKeys) k.push_back(t.key);
    return k;
  }();
  return keys;
}

bool isCriterion(const std::string& key) {
  for (const ThresholdKey& t : kThresholdKeys)
    if (key == t.key) return t.criterion;
  return false;
}

DiffOptions diffOptions(const Thresholds& t, bool named, const std::string& keyPrefix) {
  auto name = [&](const char* flag, const char* key) { return keyPrefix.empty() ? std::string(flag) : keyPrefix + key; };
  auto nonNegative = [&](const std::optional<double>& v, const char* flag, const char* key) {
    if (v && (!(*v >= 0) || !std::isfinite(*v))) throw UsageError(name(flag, key) + " must be a finite number >= 0");
  };
  nonNegative(t.fail, "--fail", "fail");
  nonNegative(t.failRelative, "--failrelative", "failrelative");
  nonNegative(t.failPercent, "--failpercent", "failpercent");
  nonNegative(t.warn, "--warn", "warn");
  nonNegative(t.warnRelative, "--warnrelative", "warnrelative");
  nonNegative(t.warnPercent, "--warnpercent", "warnpercent");
  nonNegative(t.failMean, "--fail-mean", "fail_mean");
  nonNegative(t.warnMean, "--warn-mean", "warn_mean");
  nonNegative(t.failRms, "--fail-rms", "fail_rms");
  nonNegative(t.warnRms, "--warn-rms", "warn_rms");
  nonNegative(t.blur, "--blur", "blur");
  for (const auto* v : {&t.minPsnr, &t.warnPsnr})
    if (*v && !std::isfinite(**v)) throw UsageError(name(v == &t.minPsnr ? "--min-psnr" : "--warn-psnr", v == &t.minPsnr ? "min_psnr" : "warn_psnr") + " must be a finite number (dB)");
  if (t.allowFailures && *t.allowFailures < 0)
    throw UsageError(name("--allowfailures", "allowfailures") + " must be >= 0 (got " + std::to_string(*t.allowFailures) + ")");
  if (t.downsample && (*t.downsample < 1 || *t.downsample > 4096)) throw UsageError(name("--downsample", "downsample") + " must be in [1, 4096]");
  if (t.ztest && !(*t.ztest > 0 && *t.ztest < 1)) throw UsageError(name("--ztest", "ztest") + " is a significance level in (0, 1), such as 0.01");
  if (t.downsample && *t.downsample > 1 && t.blur && *t.blur > 0)
    throw UsageError(name("--downsample", "downsample") + " and " + name("--blur", "blur") + " are two filters for the image criteria: give one");
  if (t.ztest && t.blur && *t.blur > 0)
    throw UsageError(name("--ztest", "ztest") + " takes " + name("--downsample", "downsample") + ", not " + name("--blur", "blur") +
                     ": a blur makes neighbouring pixels' statistics depend on each other, which the test assumes they do not");

  DiffOptions o;
  const double inf = std::numeric_limits<double>::infinity();
  const bool failGiven = t.fail || t.failRelative || t.failPercent, warnGiven = t.warn || t.warnRelative || t.warnPercent;
  const bool image = t.failMean || t.warnMean || t.failRms || t.warnRms || t.minPsnr || t.warnPsnr || t.ztest;
  o.fail = t.fail.value_or(o.fail);
  o.failRelative = t.failRelative.value_or(0);
  o.failPercent = t.failPercent.value_or(0);
  o.hardFail = t.hardFail && *t.hardFail >= 0 ? *t.hardFail : inf;
  o.warn = t.warn.value_or(o.warn);
  o.warnRelative = t.warnRelative.value_or(0);
  o.warnPercent = t.warnPercent.value_or(0);
  o.hardWarn = t.hardWarn && *t.hardWarn >= 0 ? *t.hardWarn : inf;
  o.allowFailures = static_cast<std::uint64_t>(t.allowFailures.value_or(0));
  o.perPixelFail = named ? failGiven : failGiven || !image;
  o.perPixelWarn = named ? warnGiven : warnGiven || !image;
  o.perceptual = t.perceptual;
  o.sameFormat = t.sameFormat;
  o.nanMatch = t.nanMatchAll;
  o.nanMatchChannels = t.nanMatchChannels;
  o.failMean = t.failMean.value_or(DiffOptions::kOff);
  o.warnMean = t.warnMean.value_or(DiffOptions::kOff);
  o.failRms = t.failRms.value_or(DiffOptions::kOff);
  o.warnRms = t.warnRms.value_or(DiffOptions::kOff);
  o.minPsnr = t.minPsnr.value_or(DiffOptions::kOff);
  o.warnPsnr = t.warnPsnr.value_or(DiffOptions::kOff);
  o.downsample = t.downsample.value_or(1);
  o.blur = t.blur.value_or(0);
  o.ztest = t.ztest.value_or(0);
  return o;
}

std::string thresholdsJson(const DiffOptions& o) {
  auto off = [](double v) { return std::isnan(v) ? std::string("null") : json::number(v); };
  auto onOff = [&](bool on, double v) { return on ? json::number(v) : std::string("null"); };
  std::string nan = o.nanMatch ? "true" : o.nanMatchChannels.empty() ? "false" : "[";
  if (nan == "[") {
    for (size_t i = 0; i < o.nanMatchChannels.size(); ++i) nan += (i ? ", " : "") + json::string(o.nanMatchChannels[i]);
    nan += "]";
  }
  return "{\"fail\": " + onOff(o.perPixelFail, o.fail) + ", \"failrelative\": " + onOff(o.perPixelFail, o.failRelative) +
         ", \"failpercent\": " + onOff(o.perPixelFail, o.failPercent) + ", \"hardfail\": " + json::number(o.hardFail) +
         ", \"warn\": " + onOff(o.perPixelWarn, o.warn) + ", \"warnrelative\": " + onOff(o.perPixelWarn, o.warnRelative) +
         ", \"warnpercent\": " + onOff(o.perPixelWarn, o.warnPercent) + ", \"hardwarn\": " + json::number(o.hardWarn) +
         ", \"allowfailures\": " + std::to_string(o.allowFailures) + ", \"nan_match\": " + nan +
         ", \"perceptual\": " + (o.perceptual ? "true" : "false") + ", \"fail_mean\": " + off(o.failMean) +
         ", \"warn_mean\": " + off(o.warnMean) + ", \"fail_rms\": " + off(o.failRms) + ", \"warn_rms\": " + off(o.warnRms) +
         ", \"min_psnr\": " + off(o.minPsnr) + ", \"warn_psnr\": " + off(o.warnPsnr) + ", \"downsample\": " + std::to_string(o.downsample) +
         ", \"blur\": " + json::number(o.blur) + ", \"ztest\": " + (o.ztest > 0 ? json::number(o.ztest) : std::string("null")) +
         ", \"same_format\": " + (o.sameFormat ? "true" : "false") + "}";
}

}  // namespace spindle::cli
