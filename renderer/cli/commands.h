#pragma once
// The subcommands of `spindle`; main.cpp only parses arguments and dispatches.
#include <string>
#include <vector>

namespace spindle::cli {

struct TransformsArgs {
  std::string scene;
  std::string frames;  // empty = the scene's range
};

int runValidate(const std::string& scene);
int runTransforms(const TransformsArgs& args);

/// Prints "ERROR: message" on stderr: the stable prefix farm error regexes look for.
void printError(const std::string& message);

}  // namespace spindle::cli
