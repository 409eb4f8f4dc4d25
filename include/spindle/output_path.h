#pragma once
/// Output patterns: every run of '#' becomes the frame number, zero-padded to the run's
/// length (`out/spin_####.exr` → `out/spin_0012.exr`; -3 → `out/spin_-003.exr`).
/// Padding never depends on the frame range, so chunks of a farm agree.
#include <string>
#include <vector>

#include "spindle/image_io.h"

namespace spindle {

bool hasFramePlaceholder(const std::string& pattern);
std::string expandOutputPattern(const std::string& pattern, int frame);

/// The pattern with its extension replaced for `format` (for `--format exr,png`).
std::string patternForFormat(const std::string& pattern, ImageFormat format);

/// Parses `--format` ("exr", "png", "exr,png"); throws UsageError.
std::vector<ImageFormat> parseFormatList(const std::string& list);

}  // namespace spindle
