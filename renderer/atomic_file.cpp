#include "spindle/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "spindle/error.h"

namespace fs = std::filesystem;

namespace spindle {

namespace {
std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "host";
  std::string h(buf);
  for (char& c : h)
    if (c == '/' || c == ' ') c = '_';
  return h.empty() ? "host" : h;
}

void syncPath(const std::string& path, int flags, const std::string& what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw RenderError("cannot open " + what + " '" + path + "' to flush it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Folders on some filesystems refuse fsync (EINVAL): the rename is still atomic.
  if (rc != 0 && !(flags & O_DIRECTORY && (err == EINVAL || err == EROFS)))
    throw RenderError("cannot flush " + what + " '" + path + "' to disk: " + std::strerror(err));
}
}  // namespace

std::string temporaryPathFor(const std::string& finalPath) {
  const fs::path p(finalPath);
  const std::string name = "." + p.filename().string() + ".tmp-" + hostName() + "-" + std::to_string(::getpid());
  return (p.parent_path() / name).string();
}

void writeAtomically(const std::string& finalPath, const std::function<void(const std::string&)>& write) {
  const fs::path p(finalPath);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RenderError("cannot create output folder '" + dir.string() + "': " + ec.message());
  std::error_code typeEc;
  if (fs::exists(p, typeEc) && !fs::is_regular_file(p, typeEc))
    throw RenderError("cannot write '" + finalPath + "': a file of another kind (folder, device) is in the way");
  const std::string tmp = temporaryPathFor(finalPath);
  // Create the temporary file ourselves first: errno says why a folder is unwritable
  // (read-only, permissions, full) where an image library would only say "cannot open".
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RenderError("cannot write '" + finalPath + "': " + std::strerror(errno));
  ::close(fd);
  try {
    write(tmp);
    syncPath(tmp, O_RDONLY, "file");
    if (::rename(tmp.c_str(), finalPath.c_str()) != 0)
      throw RenderError("cannot rename '" + tmp + "' to '" + finalPath + "': " + std::strerror(errno));
  } catch (const std::exception& e) {
    ::unlink(tmp.c_str());
    throw RenderError("cannot write '" + finalPath + "': " + e.what());
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  syncPath(dir.string(), O_RDONLY | O_DIRECTORY, "folder");
}

}  // namespace spindle
