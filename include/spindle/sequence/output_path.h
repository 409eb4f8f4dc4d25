#pragma once
/// Output patterns: every run of '#' becomes the frame number, zero-padded to the run's
/// length (`out/spin_####.exr` → `out/spin_0012.exr`; -3 → `out/spin_-003.exr`), and so
/// does every printf token `%0Nd` (padded to N) or `%d` (not padded), as Nuke and ffmpeg
/// write them (`shot.%04d.exr` → `shot.0012.exr`). A '%' that starts no such token is
/// literal. Padding never depends on the frame range, so chunks of a farm agree.
#include <string>
#include <vector>

#include "spindle/image/image_io.h"

namespace spindle {

/// Whether `pattern` has a frame token ('#' run, %0Nd or %d).
bool hasFramePlaceholder(const std::string& pattern);
/// Empty when `pattern`'s tokens are of one kind; else why not ('#' runs and %d tokens
/// mixed: which padding was meant cannot be told).
std::string framePatternProblem(const std::string& pattern);
/// Where `pattern`'s first frame token starts (npos: it has none).
size_t firstFrameToken(const std::string& pattern);
std::string expandOutputPattern(const std::string& pattern, int frame);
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
