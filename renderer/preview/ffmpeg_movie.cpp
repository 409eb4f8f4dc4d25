// encodeMovie (ffmpeg_movie.h): posix_spawn of ffmpeg, its stderr kept for the error.
#include "preview/ffmpeg_movie.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "spindle/error.h"
#include "spindle/support/atomic_file.h"

extern char** environ;

namespace spindle {

std::string findFfmpeg() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (std::filesystem::path(dir.empty() ? "." : dir) / "ffmpeg").string();
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

void encodeMovie(const std::string& framesDir, double fps, const std::string& output) {
  const std::string ffmpeg = findFfmpeg();
  if (ffmpeg.empty()) throw ModuleError("an .mp4 preview needs the ffmpeg executable (Debian package 'ffmpeg'), not found on PATH");
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.9g", fps);
  const std::string log = (std::filesystem::path(framesDir) / "ffmpeg.log").string();
  writeAtomically(output, [&](const std::string& tmp) {
    std::vector<std::string> args = {ffmpeg, "-nostdin", "-hide_banner", "-loglevel", "error", "-y", "-framerate", rate,
                                     "-i", (std::filesystem::path(framesDir) / "%06d.png").string(),
                                     "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
                                     "-movflags", "+faststart", "-f", "mp4", tmp};
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) throw RenderError("cannot run '" + ffmpeg + "'");
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::ifstream in(log);
      std::string words((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      while (!words.empty() && (words.back() == '\n' || words.back() == ' ')) words.pop_back();
      throw RenderError("ffmpeg failed (" + (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) +
                        ")" + (words.empty() ? "" : ": " + words));
    }
  });
}

}  // namespace spindle
