#pragma once
/// Frame lists: `12`, `1-48`, `1-48:2` or `1-48x2` (step), `48-1` (descending) and
/// comma lists `1-10,20,30-40:5`. Throws UsageError on anything else, an empty spec and
/// a frame listed twice included.
#include <string>
#include <vector>

namespace spindle {

std::vector<int> parseFrameSpec(const std::string& spec);

/// The same lists with fractional frames too (`12.25`, `1-2:0.25`, `3-1x0.5`), for
/// looking at a track between frames (`spindle transforms`); `render` takes whole frames
/// only. A spec without a '.' gives exactly parseFrameSpec's frames. A range holds
/// first + k·step for every k that does not pass its end (within 1e-9 of a step).
std::vector<double> parseFractionalFrameSpec(const std::string& spec);

/// Frames of chunk `taskIndex` when `frames` are cut into chunks of `chunkSize`;
/// `indexBase` is the first task's index (Slurm arrays usually start at 0 or 1).
std::vector<int> chunkOfFrames(const std::vector<int>& frames, int chunkSize, int taskIndex,
                               int indexBase);

}  // namespace spindle
