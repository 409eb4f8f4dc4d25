// A frame's files against what rendering it now would write (frame_check.h).
#include "spindle/sequence/frame_check.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "sequence/frame_metadata.h"
#include "spindle/error.h"

namespace spindle {

namespace {

/// What the attributes' names mean to a reader of check's report.
std::string described(const std::string& name) {
  if (name == "spindle:scene_hash") return "scene hash";
  if (name.rfind("spindle:", 0) == 0) return name.substr(8);
  return name;
}

/// The reason a file is not this frame, or empty.
std::string staleness(const FrameFileHeader& header, const std::map<std::string, std::string>& identity, const RenderSettings& rs) {
  std::string out;
  auto add = [&](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  if (header.width != rs.width || header.height != rs.height)
    add("resolution " + std::to_string(header.width) + "x" + std::to_string(header.height) + ", this run's " +
        std::to_string(rs.width) + "x" + std::to_string(rs.height));
  for (const auto& [name, value] : identity) {
    const auto found = header.attributes.find(name);
    if (found == header.attributes.end()) add("no " + name + " in its header (not written by this version of Spindle)");
    else if (found->second != value)
      add(described(name) + " " + found->second + ", this run's " + value +
          (name == "spindle:scene_hash" ? " (the scene file, or an image it reads, changed since the frame was rendered)" : ""));
  }
  return out;
}

}  // namespace

const char* frameStateName(FrameState state) {
  switch (state) {
    case FrameState::Ok: return "ok";
    case FrameState::Missing: return "missing";
    case FrameState::Stale: return "stale";
    case FrameState::Damaged: return "damaged";
  }
  return "missing";
}

FrameVerdict verifyFrame(const SceneDesc& scene, int frame, const std::vector<std::string>& paths,
                         const std::vector<ImageFormat>& formats) {
  FrameVerdict missing{FrameState::Ok}, stale{FrameState::Ok};
  std::map<std::string, std::string> identity;
  bool identityKnown = false;
  for (size_t k = 0; k < paths.size() && k < formats.size(); ++k) {
    const std::string& path = paths[k];
    struct stat st = {};
    const bool found = ::stat(path.c_str(), &st) == 0;
    const int error = errno;
    if (!found || !S_ISREG(st.st_mode)) {
      const std::string what = !found ? (error == ENOENT || error == ENOTDIR ? "does not exist" : std::string("cannot be read: ") + std::strerror(error))
                               : S_ISDIR(st.st_mode) ? "is a folder"
                                                     : "is not a regular file";
      if (missing.state == FrameState::Ok) missing = {FrameState::Missing, path, "it " + what};
      continue;
    }
    const FrameFileHeader header = inspectFrameFile(path, formats[k]);
    if (!header.damage.empty()) return {FrameState::Damaged, path, header.damage};
    if (!identityKnown) {
      try {
        identity = frameIdentity(frameStamp(scene, frame));
      } catch (const SceneError& e) {
        // An animated texture of this frame that no longer reads (archived, moved): what
        // the scene renders now cannot be told, so the file is not known to be it.
        return {FrameState::Stale, path, std::string("its identity cannot be told: ") + e.what()};
      }
      identityKnown = true;
    }
    const std::string why = staleness(header, identity, scene.render);
    if (!why.empty() && stale.state == FrameState::Ok) stale = {FrameState::Stale, path, why};
  }
  if (stale.state != FrameState::Ok) return stale;
  if (missing.state != FrameState::Ok) return missing;
  return {FrameState::Ok};
}

}  // namespace spindle
