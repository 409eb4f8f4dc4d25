#pragma once
// What one `spindle diff` run, or one test of `spindle suite`, compared, for the
// outputs: the text report (diff_command.cpp), the JSON document (diff_json.cpp), the
// HTML report (diff_report.cpp) and the CI formats (ci_report.cpp).
#include <limits>
#include <string>
#include <vector>

#include "spindle/image/image_diff.h"

namespace spindle::cli {

inline constexpr int kNoFrame = std::numeric_limits<int>::min();  ///< a single pair of images

struct DiffEntry {
  int frame = kNoFrame;
  std::string a, b;      ///< the files compared (a: the reference)
  std::string images;    ///< the report's images for it, relative to the report's folder (prefix)
  bool thumbnails = false;  ///< the report's images have downsized copies (`a_small.jpg`...)
  DiffReport report;
};

/// An entry for a frame on one side only: a FAILURE, reason "no reference" (A lacks it)
/// or "no frame" (B does); `message` says why ("": that the file is not there).
DiffEntry missingEntry(int frame, const std::string& a, const std::string& b, bool referenceMissing, const std::string& message = "");

struct DiffRun {
  std::string a, b;                 ///< as given (patterns for sequences)
  std::string frames;               ///< the --frames spec, "found" when discovered ("" for single images)
  std::vector<std::string> channels;  ///< as asked (empty: all)
  DiffOptions options;
  std::vector<DiffEntry> entries;
  std::string name;                 ///< a suite's test: its name (the scene file); "" for diff
  std::string source;               ///< a suite's test: its scene file, what CI annotations point at ("": the frames)
  std::string error;                ///< a suite's test that could not render or compare: why (exit 4)
  bool sequence() const { return !frames.empty(); }
  int worst() const;                ///< the exit code: the worst verdict (4 with an error)
  int count(DiffVerdict v) const;
  double maxError() const;
};

/// One frame's (or the single pair's) JSON object: the same keys for every verdict, null
/// where a measure does not apply.
std::string entryJson(const DiffEntry& e);
/// The reason as {criterion, value, limit}, or null for a pass.
std::string reasonJson(const DiffReport::Reason& r);
/// The run's summary object: counts, failing and warning frames, verdict, exit code.
std::string summaryJson(const DiffRun& run);
/// The whole run as one JSON document: for a sequence {a, b, frames_spec, channels,
/// thresholds, summary, frames: [...]}; for a single pair its entry with the thresholds.
std::string runJson(const DiffRun& run);
/// "fail_mean 0.0123 > 0.01" (a reason for people); "" for none.
std::string reasonText(const DiffReport::Reason& r);

}  // namespace spindle::cli
