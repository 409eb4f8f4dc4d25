#pragma once
// What one `spindle diff` run compared, for its three outputs: the text report
// (diff_command.cpp), the JSON document (diff_json.cpp) and the HTML report
// (diff_report.cpp).
#include <limits>
#include <string>
#include <vector>

#include "spindle/image/image_diff.h"

namespace spindle::cli {

inline constexpr int kNoFrame = std::numeric_limits<int>::min();  ///< a single pair of images

struct DiffEntry {
  int frame = kNoFrame;
  std::string a, b;      ///< the files compared
  std::string images;    ///< the report's images for it, relative to the report's folder (prefix)
  DiffReport report;
};

struct DiffRun {
  std::string a, b;                 ///< as given (patterns for sequences)
  std::string frames;               ///< the --frames spec ("" for single images)
  std::vector<std::string> channels;  ///< as asked (empty: all)
  DiffOptions options;
  std::vector<DiffEntry> entries;
  bool sequence() const { return !frames.empty(); }
  int worst() const;                ///< the exit code: the worst verdict
  int count(DiffVerdict v) const;
  double maxError() const;
};

/// One frame's (or the single pair's) JSON object.
std::string entryJson(const DiffEntry& e);
/// The thresholds as a JSON object (infinite hard limits as null).
std::string thresholdsJson(const DiffOptions& o);
/// The whole run as one JSON document: for a sequence {a, b, frames_spec, channels,
/// thresholds, summary, frames: [...]}; for a single pair its entry with the thresholds.
std::string runJson(const DiffRun& run);

}  // namespace spindle::cli
