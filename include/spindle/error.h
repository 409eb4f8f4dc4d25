#pragma once
/// Errors and the exit codes that scripts and farm managers depend on.
#include <cerrno>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace spindle {

/// Exit codes of the `spindle` command (README.md, "Exit codes").
enum ExitCode : int {
  kExitOk = 0,            ///< every requested frame is on disk
  kExitFrameFailed = 1,   ///< a frame failed to render or write; the others were written
  kExitUsage = 2,         ///< bad arguments or an invalid scene; nothing rendered
  kExitMissingInput = 3,  ///< the scene file does not exist or cannot be read (a missing texture: the scene's error, 2)
  /// Spindle's installation is incomplete: a module (spindle-oiio.so, spindle-exr-dwa.so)
  /// is missing or from another build (EX_UNAVAILABLE). `spindle diff` too.
  kExitUnavailable = 69,
  /// Stopped, run this again (EX_TEMPFAIL): SIGUSR1 (finish the frame, then stop so the
  /// scheduler requeues), or a frame this machine has not the memory for.
  kExitRetry = 75,
  kExitRequeue = kExitRetry,
  /// The task's resources are too small (EX_CONFIG): a frame needs more memory than this
  /// process may have (ulimit -v, the cgroup's memory.max: Slurm's --mem). Another
  /// attempt under the same limit fails the same way: give the task more, not a requeue.
  kExitResourcesTooSmall = 78,
  kExitInterrupted = 130, ///< SIGINT
  kExitTerminated = 143,  ///< SIGTERM
};

/// Exit codes of `spindle diff`, idiff's (README.md, "Image diff"): 0-3 are verdicts, so
/// its usage errors and unreadable files are 4 rather than kExitUsage.
enum DiffExitCode : int {
  kDiffPass = 0,
  kDiffWarn = 1,
  kDiffFail = 2,
  kDiffMismatch = 3,    ///< different sizes or channels
  kDiffUnreadable = 4,  ///< no comparison was made, or an output asked for could not be written
};

/// A place in a scene file: 1-based line and column, as editors count them.
struct SourceLoc {
  std::string file;
  int line = 0;
  int col = 0;
  std::string str() const {
    return line > 0 ? file + ":" + std::to_string(line) + ":" + std::to_string(col) : file;
  }
};

/// An invalid scene: reported as "file:line:col: message", exit code 2.
class SceneError : public std::runtime_error {
 public:
  SceneError(const SourceLoc& loc, const std::string& message)
      : std::runtime_error(loc.str() + ": " + message), loc_(loc), message_(message) {}
  const SourceLoc& loc() const { return loc_; }
  const std::string& message() const { return message_; }

 private:
  SourceLoc loc_;
  std::string message_;
};

/// A scene file that cannot be read at all (missing, unreadable): exit code 3.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Misuse of the command line (a bad frame spec, a bad output pattern): exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while rendering or writing a frame (disk full, unwritable folder): exit code 1.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while reading or writing a file, with the system's error number: it tells a
/// scheduler whether running the task again can help (failureKindOf).
class IoError : public RenderError {
 public:
  IoError(const std::string& message, int errorNumber) : RenderError(message), errorNumber_(errorNumber) {}
  int errorNumber() const { return errorNumber_; }

 private:
  int errorNumber_;
};

/// What a failed frame asks of whoever runs the task.
enum class FailureKind {
  Permanent,  ///< running it again will not help: exit 1
  BadInput,   ///< the output cannot be written here (permission, read-only): exit 2
  Retry,      ///< it may well work again, possibly elsewhere (memory, space, I/O, a lost mount): exit 75
  TooSmall,   ///< it needs more memory than the task's limit allows: exit 78
};

/// The failure kind of a system error number.
inline FailureKind failureKindOf(int errorNumber) {
  switch (errorNumber) {
    // ENOENT: a folder of the output vanished under the run (removed, a lost mount); a
    // rerun makes it again.
    case ENOMEM: case ENOSPC: case EDQUOT: case EIO: case ESTALE: case ENOTCONN: case ETIMEDOUT: case EAGAIN: case ENOENT:
      return FailureKind::Retry;
    case EACCES: case EPERM: case EROFS:
      return FailureKind::BadInput;
    default:
      return FailureKind::Permanent;
  }
}

/// A frame this machine cannot hold: its buffers could not be allocated. Exit code 75
/// (kExitRetry): another machine, or this one later, may have the memory.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A frame needs more memory than a limit on this process allows (ResourceError's case
/// when a limit is in force and the need exceeds it). Exit code 78.
class ResourcesTooSmall : public ResourceError {
 public:
  using ResourceError::ResourceError;
};

/// One of Spindle's modules (spindle-oiio.so, spindle-exr-dwa.so: loaded on demand) is
/// missing or does not match this executable: an installation problem, reported before
/// anything is read or rendered. Exit code 69 (kExitUnavailable), for every command.
class ModuleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A thread that could not be started: pthread_create's EAGAIN, a process, memory or
/// address-space limit that another machine (or this one later) may not have. TBB
/// reports it as std::runtime_error("pthread_create has failed: ..."), the standard
/// library as std::system_error. Exit code 75, as for memory.
inline bool isThreadLimit(const std::exception& e) {
  if (const auto* s = dynamic_cast<const std::system_error*>(&e))
    return s->code() == std::errc::resource_unavailable_try_again || s->code() == std::errc::not_enough_memory;
  return std::string_view(e.what()).rfind("pthread_create has failed", 0) == 0;
}

/// The exit code that an error ending the command stands for (the table above).
inline int exitCodeFor(const std::exception& e) {
  if (dynamic_cast<const SceneError*>(&e) || dynamic_cast<const UsageError*>(&e)) return kExitUsage;
  if (dynamic_cast<const InputError*>(&e)) return kExitMissingInput;
  if (dynamic_cast<const ModuleError*>(&e)) return kExitUnavailable;
  if (dynamic_cast<const ResourcesTooSmall*>(&e)) return kExitResourcesTooSmall;
  if (dynamic_cast<const ResourceError*>(&e) || dynamic_cast<const std::bad_alloc*>(&e) || isThreadLimit(e)) return kExitRetry;
  return kExitFrameFailed;
}

}  // namespace spindle
