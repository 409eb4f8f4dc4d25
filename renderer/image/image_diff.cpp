// `spindle diff`'s comparison runs in the image module (OpenImageIO's compare; see
// oiio_images.cpp); this side names verdicts and forwards the call.
#include "spindle/image/image_diff.h"

#include "image/image_module.h"
#include "spindle/error.h"

namespace spindle {

const char* verdictName(DiffVerdict v) {
  switch (v) {
    case DiffVerdict::Pass: return "PASS";
    case DiffVerdict::Warn: return "WARNING";
    case DiffVerdict::Fail: return "FAILURE";
    case DiffVerdict::Mismatch: return "MISMATCH";
    case DiffVerdict::Unreadable: return "UNREADABLE";
  }
  return "?";
}

DiffReport diffImages(const std::string& pathA, const std::string& pathB, const DiffOptions& options) {
  DiffReport report;
  modules::rethrow(image_module::get().diffImages(pathA, pathB, options, report));
  return report;
}

}  // namespace spindle
