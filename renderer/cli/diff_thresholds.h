#pragma once
// The thresholds of a comparison as `spindle diff`'s flags and a suite's `thresholds:`
// map give them (the map's keys are those of diff's JSON "thresholds"), checked and
// turned into the image stage's DiffOptions. One place, so that a flag and its key
// cannot drift apart.
#include <optional>
#include <string>
#include <vector>

#include "spindle/image/image_diff.h"

namespace spindle::cli {

/// What was given; unset: not given.
struct Thresholds {
  std::optional<double> fail, failRelative, failPercent, hardFail;
  std::optional<double> warn, warnRelative, warnPercent, hardWarn;
  std::optional<long long> allowFailures;
  std::optional<double> failMean, warnMean, failRms, warnRms, minPsnr, warnPsnr;
  std::optional<int> downsample;
  std::optional<double> blur, ztest;
  bool perceptual = false, sameFormat = false;
  /// nan_match: all channels, or these (empty and !nanMatchAll: none).
  bool nanMatchAll = false;
  std::vector<std::string> nanMatchChannels;
};

/// The options for `t`. `named` (a suite's map): a criterion the map does not name is
/// off. Otherwise (the command line) diff's defaults apply, except that once an image
/// criterion or the z-test is given the per-pixel ones apply only if given too. Throws
/// UsageError naming the flag at fault, or with a `keyPrefix` ("tests[2].thresholds.")
/// the key.
DiffOptions diffOptions(const Thresholds& t, bool named, const std::string& keyPrefix = "");

/// The keys of a suite's `thresholds:` map: those of diff's JSON "thresholds".
const std::vector<std::string>& thresholdKeys();
/// Whether `key` is a criterion (a limit a frame can cross), not a modifier of one
/// (downsample, blur, nan_match, same_format, allowfailures).
bool isCriterion(const std::string& key);

/// The thresholds as diff's JSON writes them (every key; null where off).
std::string thresholdsJson(const DiffOptions& o);

/// A comma list, each name trimmed of spaces ("R, G" is R and G).
std::vector<std::string> splitList(const std::string& s);

}  // namespace spindle::cli
