// Planning a sequence: every frame's paths before anything renders, the folders they
// need, and what a dry run would do (sequence.h).
#include <filesystem>
#include <set>
#include <system_error>

#include "spindle/scene/frame_spec.h"
#include "spindle/sequence/frame_check.h"
#include "spindle/support/atomic_file.h"
#include "spindle/sequence/output_path.h"
#include "spindle/sequence/sequence.h"

namespace fs = std::filesystem;

namespace spindle {

namespace {

bool regularFileExists(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

}  // namespace

const char* fileActionName(FileAction action) {
  switch (action) {
    case FileAction::Render: return "render";
    case FileAction::Overwrite: return "overwrite";
    case FileAction::Skip: return "skip (exists)";
    case FileAction::Refuse: return "error (exists)";
  }
  return "render";
}

SequencePlan planSequence(const SequenceRequest& request) {
  const std::vector<int> frames =
      request.chunk ? chunkOfFrames(request.frames, request.chunk->size, request.chunk->index, request.chunk->indexBase) : request.frames;
  SequencePlan plan;
  plan.existing = request.existing;
  plan.sceneName = request.sceneName;
  plan.realDate = request.realDate;
  if (request.chunk) plan.taskIndex = request.chunk->index;
  // --format's own mistakes are the command line's: named by the flag, not the scene.
  if (!request.formatList.empty()) parseFormatList(request.formatList);
  try {
    plan.formats = outputFormats(request.pattern, request.formatList);
    checkFramesFit(request.pattern, frames.size());
    checkNativePath(request.pattern);
  } catch (const UsageError& e) {
    if (request.patternLoc.line > 0) throw SceneError(request.patternLoc, e.what());  // where it is written
    throw;
  }
  const bool perFormat = plan.formats.size() > 1 || !request.formatList.empty();
  std::set<std::string> folders;
  for (int f : frames) {
    PlannedFrame planned{f, {}};
    for (ImageFormat fmt : plan.formats) {
      const std::string path = absolute(expandOutputPattern(perFormat ? patternForFormat(request.pattern, fmt) : request.pattern, f));
      folders.insert(fs::path(path).parent_path().string());
      planned.paths.push_back(path);
    }
    plan.frames.push_back(std::move(planned));
  }
  if (!request.statsFile.empty()) {
    plan.statsPath = absolute(request.statsFile);
    std::error_code ec;
    if (fs::is_directory(plan.statsPath, ec)) throw UsageError("--stats '" + request.statsFile + "' is a folder; give a file name");
    folders.insert(fs::path(plan.statsPath).parent_path().string());
  }
  plan.folders.assign(folders.begin(), folders.end());
  return plan;
}

void checkFolders(const SequencePlan& plan, bool create) {
  const std::string statsFolder = plan.statsPath.empty() ? "" : fs::path(plan.statsPath).parent_path().string();
  for (const std::string& folder : plan.folders) {
    const std::string problem = writableFolderProblem(folder, create);
    if (!problem.empty())
      throw UsageError((folder == statsFolder ? "--stats folder '" : "output folder '") + folder + "' " + problem);
  }
  // A folder where a frame's file goes would fail that frame after its render: said now.
  for (const PlannedFrame& f : plan.frames)
    for (const std::string& p : f.paths) {
      std::error_code ec;
      if (fs::is_directory(p, ec)) throw UsageError("frame " + std::to_string(f.frame) + ": '" + p + "' is a folder: the frame cannot be written there");
    }
}

DryRun dryRun(const SequencePlan& plan, const SceneDesc& scene) {
  DryRun run;
  for (const PlannedFrame& f : plan.frames) {
    bool all = true, any = false;
    std::vector<bool> exists;
    for (const std::string& p : f.paths) {
      exists.push_back(regularFileExists(p));
      all = all && exists.back();
      any = any || exists.back();
    }
    FrameVerdict verdict{FrameState::Missing};
    if (plan.existing == ExistingFiles::Skip && any) verdict = verifyFrame(scene, f.frame, f.paths, plan.formats);
    const bool skip = (plan.existing == ExistingFiles::SkipAny && all) || verdict.state == FrameState::Ok;
    const bool refuse = plan.existing == ExistingFiles::Refuse && any;
    (skip ? run.skip : refuse ? run.refuse : run.render)++;
    // A refused frame renders nothing: every one of its files is refused with it.
    for (size_t k = 0; k < f.paths.size(); ++k) {
      DryRunFile file{f.frame, f.paths[k],
                      refuse ? FileAction::Refuse : !exists[k] ? FileAction::Render : skip ? FileAction::Skip : FileAction::Overwrite, ""};
      if (file.action == FileAction::Overwrite && verdict.path == f.paths[k])
        file.replaces = std::string(frameStateName(verdict.state)) + ": " + verdict.why;
      run.files.push_back(std::move(file));
    }
  }
  run.exitCode = run.refuse > 0 ? kExitFrameFailed : kExitOk;
  return run;
}

}  // namespace spindle
