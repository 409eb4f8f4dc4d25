#pragma once
// What CI systems read of a comparison: JUnit XML (Jenkins, GitLab, GitHub's test
// reporters) and GitHub Actions' workflow commands (annotations).
#include <cstdio>
#include <string>
#include <vector>

#include "cli/diff_results.h"

namespace spindle::cli {

/// JUnit XML: a testsuite per run (a suite's test, or diff's one run), a testcase per
/// frame; a failure as <failure> with its reason, a mismatch or unreadable file as
/// <error>, a warning passes with the warning in <system-out>; a run that could not
/// render one <error> testcase. Written whole or not at all; throws RenderError.
void writeJUnit(const std::string& path, const std::string& title, const std::vector<const DiffRun*>& runs);

/// `--annotations github`: one `::error file=...::` or `::warning file=...::` line per
/// frame that fails or warns (and per run that could not render).
void printAnnotations(std::FILE* out, const std::vector<const DiffRun*>& runs);

}  // namespace spindle::cli
