#pragma once
// `spindle diff --report DIR` and `spindle suite --report DIR`: an HTML page for the
// person fixing a failed regression test, opened from a CI artefact or a laptop: no
// network, no script from elsewhere.
#include <cstddef>
#include <string>
#include <vector>

#include "cli/diff_results.h"

namespace spindle::cli {

/// Pages of more frames than this show downsized images (full size on click).
inline constexpr size_t kReportFullSizeFrames = 16;
/// The downsized images' longest side, in pixels.
inline constexpr int kReportThumbnail = 256;

/// Makes DIR (and DIR/images) ready for a report: a new or empty folder, or one holding
/// an earlier report, whose files (those its manifest, DIR/.spindle-report, lists) are
/// removed. Returns why not ("" when ready): a folder holding other files is refused, so
/// nothing a report did not write is lost.
std::string prepareReportFolder(const std::string& dir);

/// Writes DIR/index.html and DIR/report.json (`json`), a section per run (one for diff, one per
/// test for a suite), whose images the image module already wrote under DIR/images/, and
/// the manifest of every file the report holds. Throws RenderError when a file cannot be
/// written.
void writeDiffReport(const std::string& dir, const std::vector<const DiffRun*>& runs, const std::string& title, const std::string& json);

}  // namespace spindle::cli
