// Atomic output files (algorithm and policy in atomic_file.h).
#include "vos/core/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <set>
#include <string_view>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "vos/core/error.h"

namespace vos {

namespace {

// ---- the registry of live temporaries, read by the signal handler ---------------------------
// Fixed storage (no allocation, no locks): a slot is claimed with a compare-exchange, its path
// copied in, then published (state 2). The handler only reads published slots and calls only
// getpid(), unlink(), sigaction() and raise(), which are async-signal-safe.

constexpr int kSlots = 64;
constexpr int kFree = 0, kClaimed = 1, kLive = 2;
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

struct Slot {
  std::atomic<int> state{kFree};
  pid_t owner = 0;  // a forked child inherits the registry; it must not remove its parent's files
  char path[PATH_MAX];
};
Slot g_slots[kSlots];

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void remove_temps_and_reraise(int sig) {
  const int saved_errno = errno;
  const pid_t self = ::getpid();
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kLive && s.owner == self) ::unlink(s.path);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  // The signal is blocked while its handler runs, so it is delivered, with its default action
  // (terminate), as soon as this handler returns: the process still dies of `sig`.
  ::raise(sig);
  errno = saved_errno;
}

void install_signal_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      // Respect a program's own handler and an ignored signal (nohup).
      if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_reraise;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESTART;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

int register_temp(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  install_signal_handlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kClaimed, std::memory_order_acq_rel)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].owner = ::getpid();
    g_slots[i].state.store(kLive, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree, std::memory_order_release);
}

// Temporaries this process has open (full paths), so that stale-temp removal never deletes a
// live one of our own pid (pids repeat across containers and after reboots).
std::mutex g_live_mutex;
std::set<std::string> g_live;

// ---- names ----------------------------------------------------------------------------------

std::string folder_of(const std::string& p) {
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? std::string() : p.substr(0, slash + 1);  // keeps the '/'
}
std::string name_of(const std::string& p) {
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

// Follows a chain of symbolic links on the last path component (links among the folders are
// harmless: the temporary and the target share the folder however it is reached).
std::string resolve_links(const std::string& path) {
  std::string p = path;
  for (int depth = 0; depth < 40; ++depth) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    // The kernel's protected_symlinks rule, which does not apply since we follow the link
    // ourselves: in a sticky world-writable folder (/tmp) a link is followed only if it is
    // ours or the folder owner's, so nobody can plant /tmp/out.vos -> /etc/passwd for root.
    struct stat dir {};
    const std::string folder = folder_of(p);
    if (::stat(folder.empty() ? "." : folder.c_str(), &dir) == 0 && (dir.st_mode & S_ISVTX) &&
        (dir.st_mode & S_IWOTH) && st.st_uid != ::geteuid() && st.st_uid != dir.st_uid)
      throw Error(path, "is a symbolic link of another user in a shared folder: not followed");
    char buf[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf);
    if (n <= 0 || n >= ssize_t(sizeof buf)) return p;  // unreadable: let open() report it
    const std::string link(buf, std::size_t(n));
    p = link[0] == '/' ? link : folder_of(p) + link;
  }
  throw Error(path, "too many levels of symbolic links");
}

// The longest suffix ".tmp-<pid>.<n>": a pid has at most 10 digits, n at most 3.
constexpr std::size_t kMaxSuffix = 5 + 10 + 4;

std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

// "<digits>" or "<digits>.<digits>" → the pid (first number), or 0 if `s` is anything else.
long temp_pid(std::string_view s) {
  long pid = 0;
  std::size_t i = 0;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) {
    if (i >= 10) return 0;
    pid = pid * 10 + (s[i] - '0');
  }
  if (i == 0) return 0;
  if (i < s.size()) {
    if (s[i] != '.' || i + 1 == s.size()) return 0;
    for (std::size_t j = i + 1; j < s.size(); ++j)
      if (s[j] < '0' || s[j] > '9') return 0;
  }
  return pid;
}

bool process_alive(long pid) { return ::kill(pid_t(pid), 0) == 0 || errno == EPERM; }

void remove_stale_temps(const std::string& folder, const std::string& stem) {
  DIR* d = ::opendir(folder.empty() ? "." : folder.c_str());
  if (!d) return;
  const std::string prefix = stem + ".tmp-";
  const long self = ::getpid();
  while (const dirent* e = ::readdir(d)) {
    const std::string_view n = e->d_name;
    if (n.size() <= prefix.size() || n.substr(0, prefix.size()) != prefix) continue;
    const long pid = temp_pid(n.substr(prefix.size()));
    if (pid <= 0) continue;
    if (pid == self) {
      std::lock_guard lock(g_live_mutex);
      if (g_live.count(folder + std::string(n))) continue;  // ours, being written now
    } else if (process_alive(pid)) {
      continue;  // a concurrent writer
    }
    ::unlinkat(::dirfd(d), e->d_name, 0);
  }
  ::closedir(d);
}

std::string what_it_is(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

void fsync_folder(const std::string& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: the rename is already done
  ::close(fd);
}

}  // namespace

std::string atomic_temp_stem(const std::string& name) {
  if (name.size() + kMaxSuffix <= NAME_MAX) return name;
  static const char* hex = "0123456789abcdef";
  std::string stem = name.substr(0, 200) + "~";
  const std::uint64_t h = fnv1a(name);
  for (int i = 15; i >= 0; --i) stem += hex[(h >> (4 * i)) & 15];
  return stem;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  auto fail = [this](const char* what) { throw Error(path_, std::string(what) + ": " + std::strerror(errno)); };
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (!S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode))
      throw Error(path_, "not a regular file (" + what_it_is(st.st_mode) + "): cannot write an output there");
    // A stream (/dev/null, /dev/stdout, a named pipe): write into it, never replace it.
    target_ = path_;
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) fail("cannot open");
    file_ = ::fdopen(fd, "wb");
    if (!file_) {
      ::close(fd);
      fail("cannot open");
    }
    return;
  }

  target_ = resolve_links(path_);
  const std::string folder = folder_of(target_);
  const std::string stem = atomic_temp_stem(name_of(target_));
  remove_stale_temps(folder, stem);

  struct stat old {};
  const bool had_old = ::stat(target_.c_str(), &old) == 0 && S_ISREG(old.st_mode);

  const std::string base = folder + stem + ".tmp-" + std::to_string(::getpid());
  int fd = -1;
  for (int n = 0; n < 1000 && fd < 0; ++n) {
    tmp_ = n == 0 ? base : base + "." + std::to_string(n);
    fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;  // EEXIST: another writer of this process; try the next
  }
  if (fd < 0) {
    tmp_.clear();
    fail("cannot create");
  }
  {
    std::lock_guard lock(g_live_mutex);
    g_live.insert(tmp_);
  }
  slot_ = register_temp(tmp_);
  if (had_old) {
    // Owner first: chown may clear set-id bits, which the chmod then restores. Not permitted
    // (another user's file, a group we are not in): keep what we can, the mode always.
    if (::fchown(fd, old.st_uid, old.st_gid) != 0) (void)!::fchown(fd, uid_t(-1), old.st_gid);
    ::fchmod(fd, old.st_mode & 07777);
  }
  file_ = ::fdopen(fd, "wb");
  if (!file_) {  // the destructor does not run when a constructor throws: clean up here
    const int err = errno;
    ::close(fd);
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
    {
      std::lock_guard lock(g_live_mutex);
      g_live.erase(tmp_);
    }
    errno = err;
    fail("cannot create");
  }
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_ && !tmp_.empty()) {
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
    std::lock_guard lock(g_live_mutex);
    g_live.erase(tmp_);
  }
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (!file_) throw Error(path_, "write after the file was finished");
  if (n && std::fwrite(data, 1, n, file_) != n)
    throw Error(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::finish() {
  if (!file_) return;
  // A stream cannot be fsync'ed (EINVAL on pipes and /dev/null); flushing is all there is.
  if (std::fflush(file_) != 0 || (!direct() && ::fsync(fileno(file_)) != 0))
    throw Error(path_, std::string("write failed: ") + std::strerror(errno));
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw Error(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::commit() {
  if (committed_) return;
  finish();
  if (direct()) {
    committed_ = true;
    return;
  }
  if (std::rename(tmp_.c_str(), target_.c_str()) != 0)
    throw Error(path_, std::string("cannot rename temporary file: ") + std::strerror(errno));
  committed_ = true;
  unregister_temp(slot_);
  {
    std::lock_guard lock(g_live_mutex);
    g_live.erase(tmp_);
  }
  fsync_folder(folder_of(target_));
}

void write_file_atomic(const std::string& path, std::span<const std::byte> data) {
  AtomicFile f(path);
  f.write(data.data(), data.size());
  f.commit();
}

}  // namespace vos
