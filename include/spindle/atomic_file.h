#pragma once
/// Files that are whole or absent: written under a temporary name in the same folder,
/// flushed to disk, then renamed into place (rename is atomic within one filesystem).
#include <functional>
#include <string>

namespace spindle {

/// The temporary name for `finalPath`: ".<name>.tmp-<host>-<pid>" beside it, so two
/// machines of a farm writing into one shared folder never collide.
std::string temporaryPathFor(const std::string& finalPath);

/// Creates the parent folder, calls write(temporaryPath), fsyncs the file, renames it
/// to finalPath and fsyncs the folder. On any failure the temporary file is removed and
/// RenderError is thrown; an existing file at finalPath is only ever replaced whole.
void writeAtomically(const std::string& finalPath, const std::function<void(const std::string&)>& write);

}  // namespace spindle
