#include "cli/progress.h"

#include <unistd.h>

#include <cstdio>

#include "support/json.h"

namespace spindle::cli {

namespace {
/// A path as a POSIX shell quotes it, so that `Saved: '...'` reads back whatever the
/// path holds: 'it'\''s' for it's (shlex.split and sh both read it).
std::string shellQuoted(const std::string& path) {
  std::string out = "'";
  for (char c : path) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

Progress::Progress(ProgressMode mode, int totalFrames, std::FILE* out) : mode_(mode), total_(totalFrames), out_(out) {
  if (mode_ == ProgressMode::Auto) mode_ = out_ == stdout && isatty(STDOUT_FILENO) ? ProgressMode::Bar : ProgressMode::Plain;
  start_ = std::chrono::steady_clock::now();
}

void Progress::start(const std::string& scene, int threads, double buildSeconds) {
  if (mode_ == ProgressMode::Json)
    std::fprintf(out_, "{\"event\": \"start\", \"scene\": %s, \"frames\": %d, \"threads\": %d, \"build_seconds\": %s}\n",
                json::string(scene).c_str(), total_, threads, json::number(buildSeconds).c_str());
  else if (mode_ == ProgressMode::OpenJd)
    std::fprintf(out_, "openjd_status: Rendering %d frames of %s\n", total_, scene.c_str());
  std::fflush(out_);
}

void Progress::advance() { ++done_; }

void Progress::bar() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done_ > 0 ? elapsed / done_ * (total_ - done_) : 0;
  const int width = 30, filled = total_ > 0 ? width * done_ / total_ : width;
  std::string b(static_cast<size_t>(filled), '#');
  b += std::string(static_cast<size_t>(width - filled), '-');
  std::fprintf(out_, "\r[%s] %d/%d frames, ETA %.0f s ", b.c_str(), done_, total_, eta);
  barOnLine_ = done_ != total_;
  if (!barOnLine_) std::fprintf(out_, "\n");
}

void Progress::stderrLine(const std::string& line) {
  const bool redraw = mode_ == ProgressMode::Bar && barOnLine_;
  if (redraw) {
    std::fprintf(out_, "\r\033[K");
    std::fflush(out_);
  }
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  if (redraw) {
    bar();
    std::fflush(out_);
  }
}

void Progress::frameDone(const FrameRecord& r) {
  advance();
  const double percent = total_ > 0 ? 100.0 * done_ / total_ : 100;
  switch (mode_) {
    case ProgressMode::Json: {
      std::string paths = "[";
      for (size_t i = 0; i < r.paths.size(); ++i) paths += (i ? ", " : "") + json::string(r.paths[i]);
      std::fprintf(out_, "{\"event\": \"frame_done\", \"frame\": %d, \"paths\": %s, \"path\": %s, \"seconds\": %s, \"rays_per_second\": %s, \"done\": %d, \"total\": %d%s}\n",
                  r.frame, (paths + "]").c_str(), json::string(r.paths.empty() ? "" : r.paths[0]).c_str(),
                  json::number(r.stats.seconds).c_str(), json::number(r.raysPerSecond()).c_str(), done_, total_,
                  r.replaced.empty() ? "" : (", \"replaced\": " + json::string(r.replaced)).c_str());
      break;
    }
    case ProgressMode::OpenJd:
      if (!r.replaced.empty()) std::fprintf(out_, "openjd_status: Frame %d rendered again, it was %s\n", r.frame, r.replaced.c_str());
      std::fprintf(out_, "openjd_progress: %.1f\nopenjd_status: Frame %d done (%d/%d)\n", percent, r.frame, done_, total_);
      for (const auto& p : r.paths) std::fprintf(out_, "Saved: %s\n", shellQuoted(p).c_str());
      break;
    case ProgressMode::Plain:
      if (!r.replaced.empty()) std::fprintf(out_, "Frame %d rendered again, it was %s\n", r.frame, r.replaced.c_str());
      std::fprintf(out_, "Frame %d done (%d/%d)\nProgress: %.0f%%\n", r.frame, done_, total_, percent);
      for (const auto& p : r.paths) std::fprintf(out_, "Saved: %s\n", shellQuoted(p).c_str());
      break;
    case ProgressMode::Bar:
      for (const auto& p : r.paths) std::fprintf(out_, "\r\033[KSaved: %s\n", shellQuoted(p).c_str());
      bar();
      break;
    case ProgressMode::None:
    case ProgressMode::Auto:
      break;
  }
  std::fflush(out_);
}

void Progress::frameSkipped(int frame, const std::vector<std::string>& paths) {
  advance();
  const double percent = total_ > 0 ? 100.0 * done_ / total_ : 100;
  switch (mode_) {
    case ProgressMode::Json:
    {
      std::string all = "[";
      for (size_t i = 0; i < paths.size(); ++i) all += (i ? ", " : "") + json::string(paths[i]);
      std::fprintf(out_, "{\"event\": \"frame_skipped\", \"frame\": %d, \"path\": %s, \"paths\": %s], \"done\": %d, \"total\": %d}\n", frame,
                   json::string(paths.empty() ? "" : paths[0]).c_str(), all.c_str(), done_, total_);
      break;
    }
    case ProgressMode::OpenJd:
      std::fprintf(out_, "openjd_progress: %.1f\nopenjd_status: Frame %d exists, skipped (%d/%d)\n", percent, frame, done_, total_);
      break;
    case ProgressMode::Plain:
      std::fprintf(out_, "Frame %d skipped, already on disk (%d/%d)\nProgress: %.0f%%\n", frame, done_, total_, percent);
      break;
    case ProgressMode::Bar: bar(); break;
    default: break;
  }
  std::fflush(out_);
}

void Progress::error(int frame, const std::string& message) {
  if (mode_ == ProgressMode::Json)
    std::fprintf(out_, "{\"event\": \"error\", \"frame\": %s, \"message\": %s}\n", frame ? std::to_string(frame).c_str() : "null",
                json::string(message).c_str());
  else if (mode_ == ProgressMode::OpenJd && frame)
    std::fprintf(out_, "openjd_status: Frame %d failed: %s\n", frame, message.c_str());
  std::fflush(out_);
}

void Progress::end(int exitCode, int rendered, int skipped, int failed, const std::string& why, bool failedAfterFrames) {
  if (mode_ == ProgressMode::Bar && barOnLine_) std::fprintf(out_, "\n");  // the shell's prompt on a line of its own
  barOnLine_ = false;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (mode_ == ProgressMode::Json)
    std::fprintf(out_, "{\"event\": \"end\", \"exit_code\": %d, \"rendered\": %d, \"skipped\": %d, \"failed\": %d, \"seconds\": %s%s}\n",
                exitCode, rendered, skipped, failed, json::number(elapsed).c_str(),
                why.empty() ? "" : (", \"message\": " + json::string(why)).c_str());
  else if (mode_ == ProgressMode::OpenJd && (failed || failedAfterFrames || (exitCode != 0 && !why.empty())))
    std::fprintf(out_, "openjd_fail: %s\n", why.c_str());
  std::fflush(out_);
}

void Progress::planned(int frame, const std::string& path, const std::string& state, const std::string& replaces) {
  if (mode_ == ProgressMode::Json)
    std::fprintf(out_, "{\"event\": \"planned\", \"frame\": %d, \"path\": %s, \"state\": %s%s}\n", frame, json::string(path).c_str(),
                json::string(state).c_str(), replaces.empty() ? "" : (", \"replaces\": " + json::string(replaces)).c_str());
  else
    std::fprintf(out_, "frame %d %s %s%s\n", frame, path.c_str(), state.c_str(), replaces.empty() ? "" : (" (" + replaces + ")").c_str());
  std::fflush(out_);
}

void Progress::plannedEnd(int exitCode, int render, int skip, int failed, std::uint64_t memoryBytes) {
  if (mode_ == ProgressMode::Json)
    std::fprintf(out_, "{\"event\": \"end\", \"dry_run\": true, \"exit_code\": %d, \"rendered\": %d, \"skipped\": %d, \"failed\": %d, \"memory_mib\": %llu}\n",
                exitCode, render, skip, failed, static_cast<unsigned long long>((memoryBytes + (1 << 20) - 1) >> 20));
  std::fflush(out_);
}

}  // namespace spindle::cli
