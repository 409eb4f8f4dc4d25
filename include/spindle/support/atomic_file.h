#pragma once
/// Files that are whole or absent: written under a temporary name in the same folder,
/// flushed to disk, then renamed into place (rename is atomic within one filesystem).
/// The writer holds an flock on its temporary until the rename, so a temporary whose
/// lock is free belongs to no live writer: a process killed with SIGKILL left it, and a
/// later render removes it (removeStaleTemporaries).
#include <functional>
#include <string>
#include <vector>

namespace spindle {

/// The temporary name for `finalPath`: ".<name>.tmp-<host>-<pid>-<8 hex digits>" beside
/// it. Host and pid say who wrote it (for a person reading a folder listing); the random
/// digits keep it unique where containers share a host name and pids repeat.
std::string temporaryPathFor(const std::string& finalPath);

/// Whether `fileName` (no folder) has the form of one of Spindle's temporaries: the one
/// above, or ".<name>.tmp-<host>-<pid>" as Spindle 0.1 named them, for a <name> that ends
/// in .exr, .png or .json (what Spindle writes: frames, stats).
bool isTemporaryName(const std::string& fileName);

/// Creates the parent folder, creates and locks a temporary, calls write(temporaryPath),
/// fsyncs the file, renames it to finalPath, fsyncs the folder, and only then releases
/// the lock. On any failure the temporary file is removed and RenderError is thrown
/// (ResourceError passes through as it is); an existing file at finalPath is only ever
/// replaced whole.
void writeAtomically(const std::string& finalPath, const std::function<void(const std::string&)>& write);

/// writeAtomically of `text` as it is (stats, reports, meshes); a failed write is an
/// IoError carrying the system's error number.
void writeTextAtomically(const std::string& finalPath, const std::string& text);

/// Why files cannot be written into `folder` ("" when they can): with `create`, makes it
/// (as a write would) and creates and removes a probe file there, so that a read-only
/// file system or a missing permission shows before any work; without, touches nothing
/// and asks the nearest folder that exists. The reason reads after the folder's name
/// ("cannot be created: Permission denied").
std::string writableFolderProblem(const std::string& folder, bool create);

/// Removes the temporaries in `folder` (isTemporaryName) that no process holds locked,
/// and returns their paths. Touches nothing else; a folder that does not exist has none.
std::vector<std::string> removeStaleTemporaries(const std::string& folder);

}  // namespace spindle
