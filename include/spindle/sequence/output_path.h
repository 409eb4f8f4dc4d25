#pragma once
/// Output patterns: file names with frame tokens (support/frame_pattern.h), their
/// formats, and the frames on disk that one names.
#include <string>
#include <vector>

#include "spindle/image/image_io.h"
#include "spindle/support/frame_pattern.h"

namespace spindle {

/// The frames on disk that `pattern` names, in order (its folder listed once; a missing
/// folder holds none). Throws UsageError for a pattern whose token is not in the file
/// name, InputError for a folder that cannot be listed.
std::vector<int> framesOnDisk(const std::string& pattern);

/// The pattern with its extension replaced for `format` (for `--format exr,png`).
std::string patternForFormat(const std::string& pattern, ImageFormat format);

/// Parses `--format` ("exr", "png", "exr,png"); throws UsageError.
std::vector<ImageFormat> parseFormatList(const std::string& list);

/// The formats `pattern` writes: `formatList` (`--format`) when given, else the one its
/// extension names. Throws UsageError saying what would do.
std::vector<ImageFormat> outputFormats(const std::string& pattern, const std::string& formatList);

/// Throws UsageError when `frameCount` frames written to `pattern` would overwrite each
/// other (no frame token), or when its tokens mix kinds (framePatternProblem).
void checkFramesFit(const std::string& pattern, size_t frameCount);
/// Throws UsageError when `pattern` is another platform's path (a drive letter, `C:\` or
/// `C:/`, or a UNC share, `\\server`): here it would name a file in the working folder.
/// A `--path-map` rule that maps it is what is missing.
void checkNativePath(const std::string& pattern);

}  // namespace spindle
