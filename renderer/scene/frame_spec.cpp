#include "spindle/scene/frame_spec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "spindle/error.h"

namespace spindle {

namespace {
constexpr long long kMaxFrames = 10'000'000;  // a list longer than this is a typo

int parseInt(const std::string& spec, const std::string& part) {
  int value = 0;
  const char* begin = part.data();
  const char* end = begin + part.size();
  if (!part.empty() && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (part.empty() || ec != std::errc() || ptr != end)
    throw UsageError("invalid frame spec '" + spec + "': '" + part +
                     "' is not a frame number (expected N, A-B, A-B:STEP or a comma list of them" +
                     (part.find('.') != std::string::npos ? "; whole frames only: fractional frames are for spindle transforms)" : ")"));
  return value;
}
/// One item of a comma list, as text: `first` alone, or `first-last`, with an optional
/// step (`:s` or OpenCue's `xs`). Both parsers read the same grammar through it.
struct SpecItem {
  std::string first, last, step;  // last = first for a single frame; step empty: none
};

std::vector<SpecItem> splitFrameSpec(const std::string& spec) {
  std::vector<SpecItem> items;
  size_t start = 0;
  while (start <= spec.size()) {
    size_t comma = spec.find(',', start);
    if (comma == std::string::npos) comma = spec.size();
    std::string item = spec.substr(start, comma - start);
    // "1, 5, 9" from a farm form: spaces around an item are not part of it.
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) throw UsageError("invalid frame spec '" + spec + "': empty item");
    SpecItem out;
    std::string range = item;
    const size_t stepPos = item.find_first_of(":x");
    if (stepPos != std::string::npos) {
      range = item.substr(0, stepPos);
      if (stepPos + 1 == item.size())
        throw UsageError("invalid frame spec '" + spec + "': '" + item + "' has no step after its '" + item[stepPos] + "' (e.g. " +
                         range + item[stepPos] + "2)");
      out.step = item.substr(stepPos + 1);
    }
    // A '-' after the first character separates the range (a leading '-' is a sign).
    const size_t dash = range.find('-', 1);
    if (dash == std::string::npos) {
      if (!out.step.empty()) throw UsageError("invalid frame spec '" + spec + "': a step needs a range (a-b:s)");
      out.first = out.last = range;
    } else {
      out.first = range.substr(0, dash);
      out.last = range.substr(dash + 1);
    }
    items.push_back(std::move(out));
    start = comma + 1;
    if (comma == spec.size()) break;
  }
  return items;
}
}  // namespace

std::vector<int> parseFrameSpec(const std::string& spec) {
  std::vector<int> frames;
  if (spec.empty())
    throw UsageError("invalid frame spec '': it is empty (an unset variable in a job script?); expected e.g. 12, 1-48, 1-48:2, 1-10,20");
  for (const SpecItem& item : splitFrameSpec(spec)) {
    int step = 1;
    if (!item.step.empty()) {
      step = parseInt(spec, item.step);
      if (step <= 0) throw UsageError("invalid frame spec '" + spec + "': step must be positive");
    }
    const int first = parseInt(spec, item.first), last = parseInt(spec, item.last);
    const long long count = (std::llabs(static_cast<long long>(last) - first)) / step + 1;
    if (static_cast<long long>(frames.size()) + count > kMaxFrames)
      throw UsageError("invalid frame spec '" + spec + "': more than 10000000 frames");
    if (first <= last)
      for (long long f = first; f <= last; f += step) frames.push_back(static_cast<int>(f));
    else
      for (long long f = first; f >= last; f -= step) frames.push_back(static_cast<int>(f));
  }
  // A frame listed twice would be rendered twice (and fail on its own output with
  // --no-overwrite): name it.
  const auto [lo, hi] = std::minmax_element(frames.begin(), frames.end());
  const long long span = static_cast<long long>(*hi) - *lo + 1;
  auto twice = [&](int f) {
    throw UsageError("invalid frame spec '" + spec + "': frame " + std::to_string(f) + " is listed twice");
  };
  if (span <= 64LL * 1024 * 1024) {
    std::vector<bool> seen(static_cast<size_t>(span));
    for (int f : frames) {
      const auto i = static_cast<size_t>(static_cast<long long>(f) - *lo);
      if (seen[i]) twice(f);
      seen[i] = true;
    }
  } else {
    std::vector<int> sorted = frames;
    std::sort(sorted.begin(), sorted.end());
    const auto d = std::adjacent_find(sorted.begin(), sorted.end());
    if (d != sorted.end()) twice(*d);
  }
  return frames;
}

std::vector<double> parseFractionalFrameSpec(const std::string& spec) {
  if (spec.find('.') == std::string::npos) {
    const std::vector<int> whole = parseFrameSpec(spec);
    return {whole.begin(), whole.end()};
  }
  auto number = [&](const std::string& part) {
    double value = 0;
    const char* begin = part.data();
    const char* end = begin + part.size();
    if (!part.empty() && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (part.empty() || ec != std::errc() || ptr != end || !std::isfinite(value) || std::abs(value) > 1e9)
      throw UsageError("invalid frame spec '" + spec + "': '" + part +
                       "' is not a frame number (expected N, A-B, A-B:STEP or a comma list of them; fractions such as 12.25 too)");
    return value;
  };
  std::vector<double> frames;
  for (const SpecItem& item : splitFrameSpec(spec)) {
    double step = 1;
    if (!item.step.empty()) {
      step = number(item.step);
      if (!(step > 0)) throw UsageError("invalid frame spec '" + spec + "': step must be positive");
    }
    const double first = number(item.first), last = number(item.last);
    const double steps = std::floor(std::abs(last - first) / step + 1e-9);
    if (static_cast<double>(frames.size()) + steps + 1 > static_cast<double>(kMaxFrames))
      throw UsageError("invalid frame spec '" + spec + "': more than 10000000 frames");
    const double dir = last >= first ? 1 : -1;
    // Snapped to a billionth of a frame: 4.6-5:0.1 gives 4.7, not 4.699999999999999 (and
    // so meets a 4.7 listed again as a duplicate).
    for (long long k = 0; k <= static_cast<long long>(steps); ++k)
      frames.push_back(std::round((first + dir * static_cast<double>(k) * step) * 1e9) / 1e9);
  }
  std::vector<double> sorted = frames;
  std::sort(sorted.begin(), sorted.end());
  if (const auto d = std::adjacent_find(sorted.begin(), sorted.end()); d != sorted.end()) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", *d);
    throw UsageError("invalid frame spec '" + spec + "': frame " + text + " is listed twice");
  }
  return frames;
}

std::vector<int> chunkOfFrames(const std::vector<int>& frames, int chunkSize, int taskIndex,
                               int indexBase) {
  if (chunkSize <= 0) throw UsageError("--chunk-size must be at least 1 (got " + std::to_string(chunkSize) + ")");
  const long long chunk = static_cast<long long>(taskIndex) - indexBase;
  if (chunk < 0)
    throw UsageError("--task-index " + std::to_string(taskIndex) + " is below --index-base " + std::to_string(indexBase) +
                     ", the first task's index" +
                     (indexBase == 1 ? " (1 unless given; Slurm arrays declared from 0 need --index-base 0)" : ""));
  const long long begin = chunk * chunkSize;
  if (begin >= static_cast<long long>(frames.size()))
    throw UsageError("--task-index " + std::to_string(taskIndex) + " is past the last chunk (" +
                     std::to_string((frames.size() + chunkSize - 1) / chunkSize) + " chunks)");
  const long long end = std::min<long long>(begin + chunkSize, frames.size());
  return {frames.begin() + begin, frames.begin() + end};
}

}  // namespace spindle
