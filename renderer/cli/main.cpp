// spindle: the command line. Parses arguments, dispatches, and maps errors to the
// documented exit codes (README.md). The work is done in the *_command.cpp files.
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "spindle/error.h"

using namespace spindle;

int main(int argc, char** argv) {
  CLI::App app{"Spindle: keyframe animation of surfaces of revolution, ray traced with Embree"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("spindle ") + SPINDLE_VERSION);

  std::string validateScene;
  auto* validate = app.add_subcommand("validate", "Check a scene file; render nothing");
  validate->add_option("scene", validateScene, "Scene file (YAML)")->required();

  cli::TransformsArgs transforms;
  auto* transformsCmd = app.add_subcommand("transforms", "Print per-frame transforms as JSON lines");
  transformsCmd->add_option("scene", transforms.scene, "Scene file (YAML)")->required();
  transformsCmd->add_option("-f,--frames", transforms.frames, "Frames: 12, 1-48, 1-48:2, 1-10,20 (default: the scene's)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    cli::printError(e.what());
    std::fprintf(stderr, "Run 'spindle --help' for usage.\n");
    return kExitUsage;
  }

  try {
    if (*validate) return cli::runValidate(validateScene);
    if (*transformsCmd) return cli::runTransforms(transforms);
  } catch (const SceneError& e) {
    cli::printError(e.what());
    return kExitUsage;
  } catch (const UsageError& e) {
    cli::printError(e.what());
    return kExitUsage;
  } catch (const InputError& e) {
    cli::printError(e.what());
    return kExitMissingInput;
  } catch (const std::exception& e) {
    cli::printError(e.what());
    return kExitFrameFailed;
  }
  return kExitUsage;
}
