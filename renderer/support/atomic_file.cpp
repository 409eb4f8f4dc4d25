#include "spindle/support/atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <regex>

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

std::uint32_t randomTag() {
  std::uint32_t v = 0;
  if (getrandom(&v, sizeof v, 0) != static_cast<ssize_t>(sizeof v)) v = std::random_device{}();
  return v;
}

void syncPath(const std::string& path, int flags, const std::string& what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open " + what + " '" + path + "' to flush it: " + std::strerror(errno), errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Folders on some filesystems refuse fsync (EINVAL): the rename is still atomic.
  if (rc != 0 && !(flags & O_DIRECTORY && (err == EINVAL || err == EROFS)))
    throw IoError("cannot flush " + what + " '" + path + "' to disk: " + std::strerror(err), err);
}

bool sameFile(int fd, const std::string& path) {
  struct stat a = {}, b = {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

/// Creates a fresh temporary for `finalPath` and locks it; returns the descriptor.
int createLockedTemporary(const std::string& finalPath, std::string& tmp) {
  for (int attempt = 0; attempt < 16; ++attempt) {
    tmp = temporaryPathFor(finalPath);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno == EEXIST) continue;
    // errno says why a folder is unwritable (read-only, permissions, full) where an
    // image library would only say "cannot open".
    if (fd < 0) throw IoError("cannot write '" + finalPath + "': " + std::strerror(errno), errno);
    if (::flock(fd, LOCK_EX) != 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError("cannot lock '" + tmp + "': " + std::strerror(err), err);
    }
    // A cleaner may have taken the lock in the instant between open and flock, judged
    // the file stale and removed it: then start again under a new name.
    if (sameFile(fd, tmp)) return fd;
    ::close(fd);
  }
  throw RenderError("cannot write '" + finalPath + "': no free temporary name");
}
}  // namespace

std::string temporaryPathFor(const std::string& finalPath) {
  const fs::path p(finalPath);
  char tag[9];
  std::snprintf(tag, sizeof tag, "%08x", randomTag());
  const std::string name = "." + p.filename().string() + ".tmp-" + hostName() + "-" + std::to_string(::getpid()) + "-" + tag;
  return (p.parent_path() / name).string();
}

bool isTemporaryName(const std::string& fileName) {
  // Only the kinds of file Spindle writes: frames and stats.
  static const std::regex pattern(R"(\..+\.(exr|png|json)\.tmp-.+-[0-9]+(-[0-9a-f]{8})?)", std::regex::icase);
  return std::regex_match(fileName, pattern);
}

void writeAtomically(const std::string& finalPath, const std::function<void(const std::string&)>& write) {
  const fs::path p(finalPath);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output folder '" + dir.string() + "': " + ec.message(), ec.value());
  std::error_code typeEc;
  if (fs::exists(p, typeEc) && !fs::is_regular_file(p, typeEc))
    throw RenderError("cannot write '" + finalPath + "': a file of another kind (folder, device) is in the way");
  std::string tmp;
  const int lockFd = createLockedTemporary(finalPath, tmp);
  try {
    write(tmp);
    syncPath(tmp, O_RDONLY, "file");
    if (::rename(tmp.c_str(), finalPath.c_str()) != 0)
      throw IoError("cannot rename '" + tmp + "' to '" + finalPath + "': " + std::strerror(errno), errno);
  } catch (const ResourceError&) {
    ::unlink(tmp.c_str());
    ::close(lockFd);
    throw;
  } catch (const IoError& e) {
    ::unlink(tmp.c_str());
    ::close(lockFd);
    throw IoError("cannot write '" + finalPath + "': " + e.what(), e.errorNumber());  // the system's number kept
  } catch (const std::exception& e) {
    ::unlink(tmp.c_str());
    ::close(lockFd);
    throw RenderError("cannot write '" + finalPath + "': " + e.what());
  } catch (...) {
    ::unlink(tmp.c_str());
    ::close(lockFd);
    throw;
  }
  // The lock goes only after the rename: until then the temporary is visibly in use.
  ::close(lockFd);
  syncPath(dir.string(), O_RDONLY | O_DIRECTORY, "folder");
}

namespace {
/// Whether a file can be made in `dir`: one, uniquely named, created and removed at once.
/// (access() says yes for root on /proc and /sys, and on a read-only mount's folders.)
std::string probeProblem(const fs::path& dir) {
  char tag[9];
  std::snprintf(tag, sizeof tag, "%08x", randomTag());
  const std::string probe = (dir / (".spindle-write-test-" + std::to_string(::getpid()) + "-" + tag)).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}
}  // namespace

std::string writableFolderProblem(const std::string& folder, bool create) {
  const fs::path dir = folder.empty() ? fs::path(".") : fs::path(folder);
  std::error_code ec;
  if (!create) {
    // A dry run creates no folder: it probes the nearest one that exists (the one thing
    // it touches: a uniquely named file there, removed at once).
    fs::path existing = dir;
    while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
      existing = existing.parent_path();
    if (!fs::is_directory(existing, ec)) return "cannot be created: '" + existing.string() + "' is not a folder";
    if (const std::string problem = probeProblem(existing); !problem.empty())
      return (existing == dir ? "is not writable: " : "cannot be created in '" + existing.string() + "': ") + problem;
    return "";
  }
  fs::create_directories(dir, ec);
  if (ec) return "cannot be created: " + ec.message();
  if (!fs::is_directory(dir, ec)) return "cannot be created: a file of another kind is in the way";
  if (const std::string problem = probeProblem(dir); !problem.empty()) return "is not writable: " + problem;
  return "";
}

std::vector<std::string> removeStaleTemporaries(const std::string& folder) {
  std::vector<std::string> removed;
  std::error_code ec;
  fs::directory_iterator it(folder.empty() ? "." : folder, ec);
  if (ec) return removed;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    if (!isTemporaryName(name) || !it->is_regular_file(ec)) continue;
    const std::string path = it->path().string();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    // Free lock: no writer. Still the same file at that name (not renamed away by its
    // writer in the meantime): nobody else can bring it back, the name is unique.
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && sameFile(fd, path) && ::unlink(path.c_str()) == 0) removed.push_back(path);
    ::close(fd);
  }
  return removed;
}

void writeTextAtomically(const std::string& finalPath, const std::string& text) {
  writeAtomically(finalPath, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw IoError(std::strerror(errno), errno);
    int error = std::fwrite(text.data(), 1, text.size(), f) == text.size() ? 0 : errno;
    if (std::fclose(f) != 0 && error == 0) error = errno;
    if (error != 0) throw IoError(std::strerror(error), error);
  });
}

}  // namespace spindle
