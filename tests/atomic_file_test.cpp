// Temporaries: locked while written, removed when their lock is free (a writer killed
// with SIGKILL left them), never judged by the host name or pid in their name.
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "spindle/support/atomic_file.h"
#include "spindle/error.h"
#include "test_support.h"

using namespace spindle;
using test::bytesOf;
using test::TempDir;
namespace fs = std::filesystem;

namespace {
std::string touch(const fs::path& p) {
  std::ofstream(p) << "partial frame";
  return p.string();
}

/// A child process that holds an flock on `path` until the returned writer end closes.
struct LockHolder {
  pid_t pid = -1;
  int release = -1;
  explicit LockHolder(const std::string& path) {
    int ready[2], go[2];
    if (pipe(ready) != 0 || pipe(go) != 0) std::abort();
    pid = fork();
    if (pid == 0) {
      close(ready[0]);
      close(go[1]);  // else the read below never sees the parent's close
      const int fd = open(path.c_str(), O_RDWR);
      char c = flock(fd, LOCK_EX) == 0 ? 'y' : 'n';
      if (write(ready[1], &c, 1) != 1) _exit(2);
      (void)!read(go[0], &c, 1);  // returns when the parent closes its end
      _exit(0);
    }
    close(ready[1]);
    close(go[0]);
    char c = 0;
    if (read(ready[0], &c, 1) != 1 || c != 'y') std::abort();
    close(ready[0]);
    release = go[1];
  }
  ~LockHolder() {
    close(release);
    waitpid(pid, nullptr, 0);
  }
};

pid_t deadPid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

std::string hostName() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

bool contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }
}  // namespace

TEST(Temporaries, NamesAreUniqueAndRecognised) {
  const std::string a = temporaryPathFor("/out/f_0001.exr"), b = temporaryPathFor("/out/f_0001.exr");
  EXPECT_NE(a, b);  // random digits: same host name and pid still never collide
  EXPECT_EQ(fs::path(a).parent_path(), "/out");
  const std::string name = fs::path(a).filename().string();
  EXPECT_EQ(name.rfind(".f_0001.exr.tmp-" + hostName() + "-" + std::to_string(getpid()) + "-", 0), 0u) << name;
  EXPECT_TRUE(isTemporaryName(name));
  EXPECT_TRUE(isTemporaryName(".f_0010.exr.tmp-render-node-7-1234"));  // Spindle 0.1's form
  for (const char* ours : {".stats.json.tmp-h-1-0123abcd", ".F.EXR.tmp-h-2", ".f.png.tmp-h-3-89abcdef"})
    EXPECT_TRUE(isTemporaryName(ours)) << ours;
  // Other tools' temporaries in a shared folder are not Spindle's, however alike.
  for (const char* other : {"f_0001.exr", ".hidden", ".f.exr.tmp", ".f.exr.tmp-host", ".f.exr.tmp-host-abc", "x.tmp-host-12",
                            ".f.exr.tmp-host-12-XYZ", ".report.pdf.tmp-build-1234", ".foo.tmp-vm-1", "f.exr.tmp-vm-1-abcdef12"})
    EXPECT_FALSE(isTemporaryName(other)) << other;
}

// A temporary nobody holds locked is stale, whoever's name it carries; the frames, other
// files, and temporaries of live writers stay.
TEST(Temporaries, StaleOnesAreRemovedLiveOnesKept) {
  TempDir dir;
  const std::string frame = touch(dir.path / "f_0001.exr");
  const std::string notOurs = touch(dir.path / ".f_0002.exr.tmp");
  const std::string otherTool = touch(dir.path / ".report.pdf.tmp-build-1234");
  const std::string dead = touch(dir.path / (".f_0003.exr.tmp-" + hostName() + "-" + std::to_string(deadPid()) + "-0badc0de"));
  // Our own pid and host, but no lock: the pid was reused, the writer is gone.
  const std::string reused = touch(dir.path / (".f_0004.exr.tmp-" + hostName() + "-" + std::to_string(getpid()) + "-12345678"));
  const std::string old = touch(dir.path / ".f_0005.exr.tmp-vm-99999");
  // Live writers: one here, one named for another machine (a shared folder).
  const std::string live = touch(dir.path / (".f_0006.exr.tmp-" + hostName() + "-1-00000001"));
  const std::string otherHost = touch(dir.path / ".f_0007.exr.tmp-render-node-42-31337-abcdef01");
  LockHolder liveLock(live), otherLock(otherHost);

  const std::vector<std::string> removed = removeStaleTemporaries(dir.path.string());
  EXPECT_EQ(removed.size(), 3u);
  for (const std::string& p : {dead, reused, old}) {
    EXPECT_TRUE(contains(removed, p)) << p;
    EXPECT_FALSE(fs::exists(p)) << p;
  }
  for (const std::string& p : {frame, notOurs, otherTool, live, otherHost}) EXPECT_TRUE(fs::exists(p)) << p;
  EXPECT_TRUE(removeStaleTemporaries((dir.path / "missing").string()).empty());
}

TEST(Temporaries, AWriterGoneWithItsLockLeavesAStaleOne) {
  TempDir dir;
  const std::string tmp = touch(dir.path / (".f_0001.exr.tmp-" + hostName() + "-77-89abcdef"));
  {
    LockHolder writer(tmp);
    EXPECT_TRUE(removeStaleTemporaries(dir.path.string()).empty());
  }  // the writer is gone: its lock with it
  EXPECT_EQ(removeStaleTemporaries(dir.path.string()), std::vector<std::string>{tmp});
}

// While writeAtomically writes, its temporary is locked: a cleaner in this or another
// process leaves it alone, and the frame lands whole.
TEST(Temporaries, WriteInProgressIsNotStale) {
  TempDir dir;
  const std::string path = (dir.path / "f_0001.exr").string();
  std::vector<std::string> removedDuringWrite;
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream(tmp) << "frame";
    removedDuringWrite = removeStaleTemporaries(dir.path.string());
    EXPECT_TRUE(fs::exists(tmp));
  });
  EXPECT_TRUE(removedDuringWrite.empty());
  std::ifstream in(path);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "frame");
  EXPECT_EQ(static_cast<size_t>(std::distance(fs::directory_iterator(dir.path), {})), 1u);
}
