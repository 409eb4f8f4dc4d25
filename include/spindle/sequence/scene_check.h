#pragma once
/// What `spindle validate` checks beyond loading: everything `render` would find wrong
/// with the scene itself, so that a scene that validates renders. Its output pattern
/// (a format Spindle writes, a '#' when there are several frames), the modules its
/// settings need, and its tracks over its frame range (a camera or a transform that is
/// not finite in some frame).
#include <string>
#include <vector>

#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// Frames beyond this many are sampled evenly (first and last included).
inline constexpr size_t kMaxCheckedFrames = 100000;

/// Throws SceneError (at the key at fault) or ModuleError.
void checkRenderable(const SceneDesc& scene);

/// The scene's textures and environment map, read as render reads them, for each of
/// `frames` where one is animated (a frame token in its name; else the first frame's): a
/// file missing, unreadable or of channels its use cannot take is a SceneError at its key
/// (validate's check; `render` finds the same before its first frame, `export-mesh` never
/// reads them). Throws ModuleError or ResourcesTooSmall when OpenImageIO cannot be
/// loaded. Returns warnings about what the images hold (an environment brighter than a
/// half channel).
std::vector<std::string> checkSceneImages(const SceneDesc& scene, const std::vector<int>& frames);

/// render's check before any frame, without decoding: every animated texture's (and the
/// environment's) file of each of `frames` is there, opens, and where its header reads
/// (PNG, EXR, PNM/PFM, HDR) has channels its use can take. Throws SceneError at the
/// texture's key, naming the frame and the file.
void checkAnimatedAssets(const SceneDesc& scene, const std::vector<int>& frames);

/// The frames a run renders, each at its time and (with motion blur) its shutter's ends:
/// the checks each frame would fail in the renderer (a camera or a transform that is
/// not finite, an object beyond ±1e15), made before anything renders. Throws
/// SceneError("frame N: ...") at the key at fault. render's up-front refusal: its cost
/// is one evaluation of the scene per frame, as rendering it is.
void checkFrames(const SceneDesc& scene, const std::vector<int>& frames);

/// Every warning a run of the scene prints before it renders, validate's and render's
/// alike: the loader's (scene.warnings), render passes where no format written keeps
/// them, frames (the run's) in which nothing moves because they miss every track's keys.
std::vector<std::string> runWarnings(const SceneDesc& scene, const std::vector<ImageFormat>& formats, const std::vector<int>& frames);

}  // namespace spindle
