#pragma once
/// Frame tokens in a file name: every run of '#' becomes the frame number, zero-padded
/// to the run's length (`out/spin_####.exr` → `out/spin_0012.exr`; -3 → `out/spin_-003.exr`),
/// and so does every printf token `%0Nd` (padded to N) or `%d` (not padded), as Nuke and
/// ffmpeg write them (`shot.%04d.exr` → `shot.0012.exr`). A '%' that starts no such token
/// is literal. Padding never depends on the frame range, so chunks of a farm agree.
/// Output patterns and animated textures read them alike.
#include <cstddef>
#include <string>

namespace spindle {

/// Whether `pattern` has a frame token ('#' run, %0Nd or %d).
bool hasFramePlaceholder(const std::string& pattern);
/// Empty when `pattern`'s tokens are of one kind; else why not ('#' runs and %d tokens
/// mixed: which padding was meant cannot be told).
std::string framePatternProblem(const std::string& pattern);
/// Where `pattern`'s first frame token starts (npos: it has none).
size_t firstFrameToken(const std::string& pattern);
/// `pattern` with each frame token replaced by `frame` (a pattern without one: itself).
std::string expandOutputPattern(const std::string& pattern, int frame);

}  // namespace spindle
