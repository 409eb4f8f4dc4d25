#pragma once
/// Is a frame on disk the frame this scene renders? `spindle check`, `--skip-existing`
/// and a dry run ask it of each frame: its files must exist, be whole (image_io.h,
/// inspectFrameFile: no pixel decoded) and carry this scene's identity (its header's
/// scene hash, frame, time, samples, seed; the image's size).
#include <string>
#include <vector>

#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"

namespace spindle {

enum class FrameState { Ok, Missing, Stale, Damaged };
/// "ok", "missing", "stale", "damaged": check's words, in text and JSON.
const char* frameStateName(FrameState state);

struct FrameVerdict {
  FrameState state = FrameState::Missing;
  std::string path;  ///< the file that decided (empty when ok)
  /// Why, in one line (empty when ok). Stale names every attribute that differs, the
  /// file's value and this run's.
  std::string why;
  /// "'PATH': WHY", or empty when ok.
  std::string reason() const { return path.empty() ? why : "'" + path + "': " + why; }
};

/// Judges the files of `frame` (`paths`, one per format of `formats`) against `scene`
/// (with the run's overrides applied). Of several files, a damaged one decides, then a
/// stale one, then a missing one.
FrameVerdict verifyFrame(const SceneDesc& scene, int frame, const std::vector<std::string>& paths,
                         const std::vector<ImageFormat>& formats);

}  // namespace spindle
