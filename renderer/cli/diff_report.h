#pragma once
// `spindle diff --report DIR`: an HTML page for the person fixing a failed regression
// test, opened from a CI artefact or a laptop: no network, no script from elsewhere.
#include <string>

#include "cli/diff_results.h"

namespace spindle::cli {

/// Writes DIR/index.html and DIR/report.json (runJson) for `run`, whose images the image
/// module already wrote under DIR/images/. Throws RenderError when a file cannot be written.
void writeDiffReport(const std::string& dir, const DiffRun& run);

}  // namespace spindle::cli
