// Finds and loads spindle-oiio.so (image_module.h): $SPINDLE_IMAGE_MODULE if set, else
// beside the executable (the build tree), else ../lib/spindle/ (an installed tree).
#include "image_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

#include "spindle/error.h"

namespace fs = std::filesystem;

namespace spindle::image_module {

namespace {

std::atomic<bool> isLoaded{false};

std::vector<std::string> candidates() {
  if (const char* forced = std::getenv(kPathVariable); forced && *forced) return {forced};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {kFileName};  // the dynamic loader's own search path
  const fs::path dir = exe.parent_path();
  return {(dir / kFileName).string(), (dir / ".." / "lib" / "spindle" / kFileName).lexically_normal().string()};
}

const Api* load(std::string& why) {
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (path.find('/') != std::string::npos && !fs::exists(path, ec)) {
      why += (why.empty() ? "" : "; ") + path + ": no such file";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      why += (why.empty() ? "" : "; ") + std::string(dlerror());
      continue;
    }
    auto entry = reinterpret_cast<EntryPoint>(dlsym(handle, kEntryPoint));
    const Api* api = entry ? entry() : nullptr;
    if (!api || api->abiVersion != kAbiVersion || std::string(api->spindleVersion) != SPINDLE_VERSION ||
        api->imageDataSize != sizeof(ImageData) || api->diffOptionsSize != sizeof(DiffOptions) ||
        api->diffReportSize != sizeof(DiffReport)) {
      why += (why.empty() ? "" : "; ") + path + ": built from other Spindle sources (rebuild both)";
      dlclose(handle);
      continue;
    }
    return api;  // kept loaded for the life of the process
  }
  return nullptr;
}

}  // namespace

const Api& get() {
  static std::mutex mutex;
  static const Api* api = nullptr;
  static std::string why;
  std::lock_guard lock(mutex);
  if (!api && why.empty()) {
    api = load(why);
    isLoaded = api != nullptr;
  }
  if (!api)
    throw ImageModuleError("cannot load Spindle's image module (OpenImageIO), which reading images needs: " + why +
                           ". It is built beside the spindle executable; set " + kPathVariable + " to its path if it is elsewhere");
  return *api;
}

bool loaded() { return isLoaded; }

}  // namespace spindle::image_module
