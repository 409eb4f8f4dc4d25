// writePreview (preview.h): which frames, which kind, then the image module does the
// pictures and, for a movie, ffmpeg the encoding.
#include "spindle/preview/preview.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "image/image_module.h"
#include "preview/ffmpeg_movie.h"
#include "spindle/error.h"
#include "spindle/sequence/output_path.h"

namespace spindle {

namespace fs = std::filesystem;

namespace {

enum class Kind { Sheet, Gif, Movie };

Kind kindOf(const std::string& output) {
  std::string ext = fs::path(output).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return Kind::Sheet;
  if (ext == ".gif") return Kind::Gif;
  if (ext == ".mp4") return Kind::Movie;
  throw UsageError("preview output '" + output + "': name a .png (contact sheet), .gif or .mp4");
}

/// Where the labels' font is: Debian's fonts-dejavu-core.
std::string labelFont() {
  for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
    if (access(f, R_OK) == 0) return f;
  throw ModuleError("a contact sheet's labels need the DejaVu Sans font (Debian package 'fonts-dejavu-core'), not found in /usr/share/fonts");
}

}  // namespace

int gifDelayFor(double fps) { return std::max(1, static_cast<int>(std::lround(100.0 / fps))); }

void checkPreview(const PreviewOptions& o, bool create) {
  const Kind kind = kindOf(o.output);
  const bool oneFile = o.frames && o.frames->size() == 1;  // a one-frame run's output needs no '#'
  if (!hasFramePlaceholder(o.pattern) && !oneFile)
    throw UsageError("preview: '" + o.pattern + "' needs a run of '#' (or %04d) for the frame number");
  if (const std::string problem = framePatternProblem(o.pattern); !problem.empty()) throw UsageError("preview: " + problem);
  if (hasFramePlaceholder(o.output)) throw UsageError("preview output '" + o.output + "': one file, no '#' or %d");
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw UsageError("preview fps must be > 0 (got " + std::to_string(o.fps) + ")");
  // The output's folder: made now (or, for a dry run, only checked), so that a render
  // learns before its first frame that the preview could not be written.
  const fs::path parent = fs::absolute(fs::path(o.output)).parent_path();
  std::error_code ec;
  fs::path existing = parent;
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path()) existing = existing.parent_path();
  if (!fs::is_directory(existing, ec)) throw UsageError("preview output '" + o.output + "': '" + existing.string() + "' is not a folder");
  if (create) {
    fs::create_directories(parent, ec);
    if (ec) throw UsageError("preview output '" + o.output + "': cannot make its folder: " + ec.message());
  }
  if (fs::exists(parent, ec) && access(parent.c_str(), W_OK) != 0)
    throw UsageError("preview output '" + o.output + "': its folder is not writable");
  if (o.columns < 0) throw UsageError("--columns must be >= 0 (0: up to 8)");
  if (o.width < 0 || o.width > 16384) throw UsageError("--width must be in [0, 16384] (0: the default)");
  image_module::requirePresent();  // found now, loaded only when the preview is made
  if (kind == Kind::Movie && findFfmpeg().empty())
    throw ModuleError("an .mp4 preview needs the ffmpeg executable (Debian package 'ffmpeg'), not found on PATH");
  if (kind == Kind::Sheet) labelFont();
}

PreviewSummary writePreview(const PreviewOptions& o) {
  checkPreview(o, true);
  const Kind kind = kindOf(o.output);
  PreviewJob job;
  job.frames = o.frames ? *o.frames : framesOnDisk(o.pattern);
  if (job.frames.empty()) throw InputError("preview: no frames on disk match '" + o.pattern + "'");
  for (int f : job.frames) {
    job.files.push_back(expandOutputPattern(o.pattern, f));
    std::error_code ec;
    if (!fs::is_regular_file(job.files.back(), ec))
      throw InputError("preview: frame " + std::to_string(f) + " ('" + job.files.back() + "') does not exist");
  }
  job.width = o.width;
  job.columns = o.columns;
  job.gifDelay = gifDelayFor(o.fps);
  PreviewSummary summary;
  summary.frames = static_cast<int>(job.frames.size());
  const fs::path parent = fs::path(o.output).parent_path();
  const auto& api = image_module::get();
  PreviewMade made;
  if (kind == Kind::Movie) {
    // The frames as PNGs in a temporary folder beside the output, removed whatever happens.
    std::string dir = ((parent.empty() ? fs::path(".") : parent) / ".spindle-preview-XXXXXX").string();
    if (!mkdtemp(dir.data())) throw RenderError("cannot make a temporary folder beside '" + o.output + "'");
    struct Remove {
      std::string d;
      ~Remove() {
        std::error_code ec;
        fs::remove_all(d, ec);
      }
    } remove{dir};
    job.kind = PreviewJob::PngFrames;
    job.output = dir;
    modules::rethrow(api.makePreview(job, made));
    encodeMovie(dir, o.fps, o.output);
    summary.kind = "MP4";
  } else {
    job.kind = kind == Kind::Gif ? PreviewJob::Gif : PreviewJob::ContactSheet;
    if (kind == Kind::Sheet) job.font = labelFont();
    job.output = o.output;
    modules::rethrow(api.makePreview(job, made));
    summary.kind = kind == Kind::Gif ? "GIF" : "contact sheet";
    if (kind == Kind::Gif) summary.gifDelay = job.gifDelay;
  }
  summary.width = made.width, summary.height = made.height, summary.columns = made.columns, summary.rows = made.rows;
  return summary;
}

}  // namespace spindle
