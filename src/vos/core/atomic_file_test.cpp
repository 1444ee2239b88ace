#include "vos/core/atomic_file.h"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_data.h"
#include "vos/core/error.h"

namespace vos {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

void write_text(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.write(text.data(), text.size());
  f.commit();
}

// Every entry of `dir` whose name contains ".tmp-".
std::vector<std::string> temps_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().filename());
  return out;
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

TEST(AtomicFile, CommitReplacesAndAnUncommittedWriterLeavesTheOldFile) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "a.bin";
  write_text(out, "first");
  {
    AtomicFile f(out);
    f.write("second", 6);
    EXPECT_EQ(temps_in(dir).size(), 1u);
  }  // destroyed without commit
  EXPECT_EQ(slurp(out), "first");
  EXPECT_TRUE(temps_in(dir).empty());
  write_text(out, "third");
  EXPECT_EQ(slurp(out), "third");
  EXPECT_TRUE(temps_in(dir).empty());
}

TEST(AtomicFile, FinishClosesEarlyAndCommitOnlyRenames) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "late.bin";
  spit(out, "old");
  {
    AtomicFile f(out);
    f.write("new", 3);
    f.finish();
    EXPECT_THROW(f.write("x", 1), Error);
    EXPECT_EQ(slurp(out), "old");
    EXPECT_EQ(slurp(f.temp_path()), "new");
  }  // finished but never committed: removed
  EXPECT_EQ(slurp(out), "old");
  EXPECT_TRUE(temps_in(dir).empty());
  AtomicFile g(out);
  g.write("newer", 5);
  g.finish();
  g.commit();
  EXPECT_EQ(slurp(out), "newer");
}

// Defect 4: a device node or FIFO output was replaced by a regular file (as root, -o /dev/null
// destroyed /dev/null). A private copy of the null device (mknod, root only) shows it safely.
TEST(AtomicFile, CharacterDeviceIsWrittenDirectlyNeverReplaced) {
  const auto dir = testing::temp_dir();
  const std::string dev = dir / "null";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root";
  AtomicFile f(dev);
  EXPECT_TRUE(f.direct());
  f.write("discarded", 9);
  f.commit();
  EXPECT_TRUE(S_ISCHR(mode_of(dev)));
  EXPECT_TRUE(temps_in(dir).empty());
}

TEST(AtomicFile, FifoIsWrittenIntoNeverReplaced) {
  const auto dir = testing::temp_dir();
  const std::string fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int rd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // a reader, so the writer's open returns
  ASSERT_GE(rd, 0);
  write_text(fifo, "through the pipe");
  char buf[64] = {};
  const ssize_t n = ::read(rd, buf, sizeof buf);
  ::close(rd);
  EXPECT_EQ(std::string(buf, n > 0 ? std::size_t(n) : 0), "through the pipe");
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo)));
  EXPECT_TRUE(temps_in(dir).empty());
}

TEST(AtomicFile, DirectoryOutputIsRefusedWithAOneLineMessage) {
  const auto dir = testing::temp_dir();
  fs::create_directory(dir / "d");
  try {
    AtomicFile f((dir / "d").string());
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("a directory"), std::string::npos) << m;
    EXPECT_NE(m.find((dir / "d").string()), std::string::npos) << m;
  }
  EXPECT_TRUE(fs::is_directory(dir / "d"));
  EXPECT_TRUE(temps_in(dir).empty());
}

// Defect 10: rewriting a file reset its mode to 0666 & ~umask.
TEST(AtomicFile, RewriteKeepsModeAndOwner) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "private.vos";
  write_text(out, "v1");
  ASSERT_EQ(::chmod(out.c_str(), 0600), 0);
  const bool root = ::geteuid() == 0;
  if (root) {
    ASSERT_EQ(::chown(out.c_str(), 12345, 23456), 0);
  }
  write_text(out, "v2");
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  if (root) {
    EXPECT_EQ(st.st_uid, 12345u);
    EXPECT_EQ(st.st_gid, 23456u);
  }
  EXPECT_EQ(slurp(out), "v2");
  ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
  write_text(out, "v3");
  EXPECT_EQ(mode_of(out) & 07777, 0640u);
}

// Defect 10: an output symlink was replaced by a regular file instead of writing its target.
TEST(AtomicFile, SymlinkOutputWritesItsTargetAndStaysALink) {
  const auto dir = testing::temp_dir();
  fs::create_directories(dir / "data");
  fs::create_directories(dir / "links");
  spit(dir / "data/model.vos", "old");
  fs::create_symlink("../data/model.vos", dir / "links/model.vos");  // relative, other folder
  fs::create_symlink("model.vos", dir / "links/chain.vos");          // a chain of two links
  write_text(dir / "links/chain.vos", "new");
  EXPECT_TRUE(S_ISLNK(mode_of(dir / "links/chain.vos")));
  EXPECT_TRUE(S_ISLNK(mode_of(dir / "links/model.vos")));
  EXPECT_EQ(slurp(dir / "data/model.vos"), "new");
  EXPECT_TRUE(temps_in(dir / "data").empty());
  EXPECT_TRUE(temps_in(dir / "links").empty());
  // A dangling link creates its target.
  fs::create_symlink("../data/fresh.vos", dir / "links/fresh.vos");
  write_text(dir / "links/fresh.vos", "made");
  EXPECT_TRUE(S_ISLNK(mode_of(dir / "links/fresh.vos")));
  EXPECT_EQ(slurp(dir / "data/fresh.vos"), "made");
  // A loop is an error, not a hang.
  fs::create_symlink("loop2", dir / "links/loop1");
  fs::create_symlink("loop1", dir / "links/loop2");
  EXPECT_THROW(write_text(dir / "links/loop1", "x"), Error);
}

TEST(AtomicFile, AnotherUsersLinkInAStickyFolderIsNotFollowed) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to make a link owned by another user";
  const auto dir = testing::temp_dir();
  fs::create_directories(dir / "tmp");
  ASSERT_EQ(::chmod((dir / "tmp").c_str(), 01777), 0);
  spit(dir / "victim", "precious");
  fs::create_symlink(dir / "victim", dir / "tmp/out.vos");
  ASSERT_EQ(::lchown((dir / "tmp/out.vos").c_str(), 12345, 12345), 0);
  EXPECT_THROW(write_text(dir / "tmp/out.vos", "overwritten"), Error);
  EXPECT_EQ(slurp(dir / "victim"), "precious");
  // Our own link there is followed.
  fs::create_symlink(dir / "victim", dir / "tmp/mine.vos");
  write_text(dir / "tmp/mine.vos", "mine");
  EXPECT_EQ(slurp(dir / "victim"), "mine");
}

// Defect 10: a legal 251-byte name failed because ".tmp-<pid>" made the temporary too long.
TEST(AtomicFile, LongestLegalNamesWork) {
  const auto dir = testing::temp_dir();
  for (std::size_t len : {240u, 251u, 255u}) {
    const std::string name = std::string(len - 4, 'n') + ".vos";
    write_text(dir / name, "long");
    EXPECT_EQ(slurp(dir / name), "long") << len;
    EXPECT_LE(atomic_temp_stem(name).size() + 19, std::size_t(NAME_MAX)) << len;
  }
  EXPECT_TRUE(temps_in(dir).empty());
  // Distinct long names get distinct stems (the hash covers the whole name).
  EXPECT_NE(atomic_temp_stem(std::string(250, 'a') + "1"), atomic_temp_stem(std::string(250, 'a') + "2"));
  EXPECT_EQ(atomic_temp_stem("short.vos"), "short.vos");
}

pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;  // reaped: no process has this pid (until it is reused, which takes a while)
}

// Defect 9: temporaries of killed writers stayed for ever.
TEST(AtomicFile, AWriteRemovesStaleTemporariesOfItsOwnNameOnly) {
  const auto dir = testing::temp_dir();
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(::getppid());
  spit(dir / ("out.vos.tmp-" + dead), "stale");
  spit(dir / ("out.vos.tmp-" + dead + ".2"), "stale");
  spit(dir / ("out.vos.tmp-" + alive), "a concurrent writer");
  spit(dir / ("other.vos.tmp-" + dead), "another output's");
  spit(dir / "out.vos.tmp-notapid", "not ours");
  // A temp with our own pid that this process does not have open: left by an earlier process
  // that had the same pid (containers reuse pids).
  spit(dir / ("out.vos.tmp-" + std::to_string(::getpid()) + ".7"), "stale, same pid");
  write_text(dir / "out.vos", "fresh");
  EXPECT_FALSE(fs::exists(dir / ("out.vos.tmp-" + dead)));
  EXPECT_FALSE(fs::exists(dir / ("out.vos.tmp-" + dead + ".2")));
  EXPECT_FALSE(fs::exists(dir / ("out.vos.tmp-" + std::to_string(::getpid()) + ".7")));
  EXPECT_TRUE(fs::exists(dir / ("out.vos.tmp-" + alive)));
  EXPECT_TRUE(fs::exists(dir / ("other.vos.tmp-" + dead)));
  EXPECT_TRUE(fs::exists(dir / "out.vos.tmp-notapid"));
  EXPECT_EQ(slurp(dir / "out.vos"), "fresh");
  // Also for hash-shortened names.
  const std::string longname = std::string(250, 'L') + ".vos";
  spit(dir / (atomic_temp_stem(longname) + ".tmp-" + dead), "stale");
  write_text(dir / longname, "x");
  EXPECT_FALSE(fs::exists(dir / (atomic_temp_stem(longname) + ".tmp-" + dead)));
}

TEST(AtomicFile, TwoWritersOfOneOutputInOneProcessDoNotCollide) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "same.vos";
  AtomicFile a(out);
  AtomicFile b(out);
  EXPECT_NE(a.temp_path(), b.temp_path());
  a.write("a", 1);
  b.write("b", 1);
  a.commit();
  b.commit();
  EXPECT_EQ(slurp(out), "b");
  EXPECT_TRUE(temps_in(dir).empty());
}

// Defect 9: SIGTERM/SIGINT while writing left "<out>.tmp-<pid>". A forked child writes slowly;
// the parent kills it mid-write and checks that the child still died of that signal, that the
// temporary is gone and that the previous output is intact.
void kill_writer_and_check(int sig) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "model.vos";
  spit(out, "previous");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    try {
      AtomicFile f(out);
      f.write("partial", 7);
      std::fflush(f.handle());
      (void)!::write(ready[1], "r", 1);
      for (int i = 0; i < 1000; ++i) {  // ~10 s of slow writing; the parent kills us long before
        f.write("more", 4);
        ::usleep(10000);
      }
      f.commit();
    } catch (...) {
    }
    ::_exit(3);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  EXPECT_EQ(temps_in(dir).size(), 1u);  // the child is mid-write
  ASSERT_EQ(::kill(child, sig), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
  EXPECT_EQ(WTERMSIG(status), sig);
  EXPECT_TRUE(temps_in(dir).empty());
  EXPECT_EQ(slurp(out), "previous");
}

TEST(AtomicFile, SigtermWhileWritingRemovesTheTemporary) { kill_writer_and_check(SIGTERM); }
TEST(AtomicFile, SigintWhileWritingRemovesTheTemporary) { kill_writer_and_check(SIGINT); }

TEST(AtomicFile, SigkillLeavesATemporaryThatTheNextWriteRemoves) {
  const auto dir = testing::temp_dir();
  const std::string out = dir / "model.vos";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    AtomicFile f(out);
    (void)!::write(ready[1], "r", 1);
    ::pause();
    ::_exit(3);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(temps_in(dir).size(), 1u);
  write_text(out, "next");
  EXPECT_TRUE(temps_in(dir).empty());
}

}  // namespace
}  // namespace vos
