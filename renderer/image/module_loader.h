#pragma once
// Spindle's modules: code whose libraries are costly to load, in shared objects of its
// own that the executable dlopens only when a command needs them. Each one is built
// from the same sources as the executable and beside it; its entry point returns a
// table of functions that starts with a ModuleHeader, checked before any call. No
// exception crosses the boundary: calls return a ModuleStatus.
//   spindle-oiio.so     OpenImageIO: reading and comparing any image (`spindle diff`)
//   spindle-exr-dwa.so  OpenEXR's C++ library: DWAA/DWAB frames, which its Core cannot write
#include <cstddef>
#include <string>

namespace spindle::modules {

/// Where to look first (a folder holding the modules); then beside the executable, then
/// ../lib/spindle/ beside it (an installed tree).
inline constexpr const char* kDirVariable = "SPINDLE_MODULE_DIR";

struct ModuleHeader {
  int abiVersion;
  const char* spindleVersion;
  size_t tableSize;  ///< sizeof the module's function table, as the module was built
};

/// How a call ended: Ok, or the error the caller rethrows.
struct ModuleStatus {
  enum Kind { Ok, Input, Render, Resource, Io } kind = Ok;
  std::string message;
  int errorNumber = 0;  ///< Io: the system's error number (a full disk, a lost mount)
};

/// Loads `fileName` once and returns its entry point's table, after checking its header
/// against `abiVersion`, this executable's version and `tableSize`: the first folder that
/// holds a matching one wins. Throws ModuleError (naming the module, what it is for, and
/// every place it looked) when none does.
const void* load(const char* fileName, const char* entryPoint, int abiVersion, size_t tableSize, const char* purpose);

/// Throws ModuleError (as load would) when no folder holds a file `fileName`: a check that
/// loads nothing, for a command that needs the module only later (render --preview).
void requirePresent(const char* fileName, const char* purpose);

/// Rethrows a failed status as the exception it stands for.
void rethrow(const ModuleStatus& status);

}  // namespace spindle::modules
