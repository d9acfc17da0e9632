#include "data/FileBytes.hpp"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <system_error>

#include "core/Error.hpp"

namespace lcpr {
namespace {

std::string errnoText() {
  return std::strerror(errno);
}

// Temporary files of writes in progress, for removePendingTempFiles() in a signal handler: fixed
// storage (no allocation) and a state per slot: free, being filled, ready.
constexpr int kPendingSlots = 64;
enum SlotState : int { kFree = 0, kFilling = 1, kReady = 2 };
std::atomic<int> g_slot_state[kPendingSlots];
char g_slot_path[kPendingSlots][PATH_MAX];

int registerPending(const char* path) noexcept {
  const std::size_t len = std::strlen(path);
  if (len >= PATH_MAX) return -1;
  for (int i = 0; i < kPendingSlots; ++i) {
    int expected = kFree;
    if (g_slot_state[i].compare_exchange_strong(expected, kFilling)) {
      std::memcpy(g_slot_path[i], path, len + 1);
      g_slot_state[i].store(kReady);
      return i;
    }
  }
  return -1;
}

void unregisterPending(int slot) noexcept {
  if (slot >= 0) g_slot_state[slot].store(kFree);
}

/// Writes all of [data, data + size) to fd; returns false with errno set on failure.
bool writeAll(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

const char* specialKind(mode_t mode) {
  if (S_ISCHR(mode)) return "character device";
  if (S_ISBLK(mode)) return "block device";
  if (S_ISFIFO(mode)) return "FIFO";
  return "special file";
}

/// The file an atomic write replaces: `path` itself, or the target of a symbolic link to a
/// regular file (the link stays). Returns false (and sets mode) for a device or a FIFO, which
/// are written in place; throws for what can be neither.
bool atomicTarget(const std::filesystem::path& path, std::filesystem::path& target, mode_t& mode) {
  if (path.empty()) throw Error("output path is empty");
  target = path;
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) != 0) return true;  // a new file (or an unreachable folder: open says)
  struct stat st = lst;
  if (S_ISLNK(lst.st_mode)) {
    if (::stat(path.c_str(), &st) != 0)
      throw Error::at(path.string(), "is a symbolic link to a missing file (" + errnoText() + ")");
    if (S_ISREG(st.st_mode)) {
      std::error_code ec;
      target = std::filesystem::canonical(path, ec);
      if (ec) throw Error::at(path.string(), "cannot resolve the symbolic link: " + ec.message());
    }
  }
  mode = st.st_mode;
  if (S_ISREG(mode)) return true;
  if (S_ISDIR(mode)) throw Error::at(path.string(), "is a directory, not a file");
  if (S_ISSOCK(mode)) throw Error::at(path.string(), "is a socket; cannot write a file there");
  return false;
}

/// One file of writeFilesAtomic: a temporary file beside the target, renamed into place by
/// commit(), or a device or FIFO written in place. The destructor removes a temporary file that
/// was not committed.
class FileWrite {
 public:
  explicit FileWrite(const std::filesystem::path& path) : path_(path) {
    if (!atomicTarget(path, target_, mode_)) {
      openInPlace();
      return;
    }
    removeStaleTemporaries(target_);
    tmp_ = target_.string() + ".tmp." + std::to_string(::getpid());
    pending_ = std::make_unique<PendingTempFile>(tmp_);
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error::at(path.string(), "cannot create " + tmp_.string() + ": " + errnoText());
  }
  ~FileWrite() {
    if (fd_ >= 0) ::close(fd_);
    if (!tmp_.empty() && !committed_) ::unlink(tmp_.c_str());
  }
  FileWrite(const FileWrite&) = delete;
  FileWrite& operator=(const FileWrite&) = delete;

  /// Writes the next piece; after a failed write, drops it (finish() reports the failure).
  void append(const void* data, std::size_t size) noexcept {
    if (failed_errno_ != 0) return;
    if (!writeAll(fd_, data, size)) failed_errno_ = errno != 0 ? errno : EIO;
  }

  /// Reports a failed write, syncs and closes the file. Throws lcpr::Error naming the file.
  void finish() {
    const std::string failed_write = failed_errno_ != 0 ? std::strerror(failed_errno_) : "";
    if (tmp_.empty()) {  // in place
      if (!failed_write.empty())
        throw Error::at(path_.string(),
                        std::string("write to the ") + specialKind(mode_) + " failed (" + failed_write + ")");
      ::close(fd_);
      fd_ = -1;
      return;
    }
    if (!failed_write.empty()) throw fail("write failed", failed_write);
    if (::fsync(fd_) != 0) throw fail("fsync failed", errnoText());
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0)  // NFS and some FUSE file systems report a failed write only here
      throw fail("close failed", errnoText());
  }

  /// Renames the temporary file over the target and makes the rename durable.
  void commit() {
    if (tmp_.empty()) return;
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) throw fail("rename failed", errnoText());
    committed_ = true;
    const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : ".";
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }

 private:
  /// A device or FIFO: opened without O_CREAT / O_TRUNC, never replaced.
  void openInPlace() {
    const bool fifo = S_ISFIFO(mode_);
    // A FIFO opened for writing blocks until a reader comes; O_NONBLOCK fails at once instead.
    fd_ = ::open(path_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | (fifo ? O_NONBLOCK : 0));
    if (fd_ < 0) {
      if (fifo && errno == ENXIO) throw Error::at(path_.string(), "FIFO has no reader; nothing written");
      throw Error::at(path_.string(),
                      std::string("cannot open the ") + specialKind(mode_) + ": " + errnoText());
    }
    if (fifo) ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
  }

  Error fail(const char* what, const std::string& why) const {
    return Error::at(path_.string(),
                     std::string(what) + " (" + why + "); the previous file, if any, is intact");
  }

  std::filesystem::path path_;
  std::filesystem::path target_;
  std::filesystem::path tmp_;  // empty: written in place
  mode_t mode_ = 0;
  std::unique_ptr<PendingTempFile> pending_;
  int fd_ = -1;
  int failed_errno_ = 0;  // why the first failed write failed
  bool committed_ = false;
};

}  // namespace

std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error::at(path.string(), "cannot open: " + errnoText());
  std::vector<std::uint8_t> bytes;
  // A regular file's size up front: reading a 374 MB checkpoint into a growing buffer would copy
  // it again at every doubling. The loop still reads to the end, whatever the size was.
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    bytes.reserve(static_cast<std::size_t>(st.st_size) + 1);
  std::uint8_t buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errnoText();
      ::close(fd);
      throw Error::at(path.string(), "read failed: " + why);
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buf, buf + n);
  }
  ::close(fd);
  return bytes;
}

void writeFileAtomic(const std::filesystem::path& path, const void* data, std::size_t size) {
  writeFilesAtomic({path}, [&](const ByteSink& sink) { sink(data, size); });
}

void writeFilesAtomic(const std::vector<std::filesystem::path>& paths, const ByteProducer& produce) {
  std::vector<std::unique_ptr<FileWrite>> files;
  files.reserve(paths.size());
  for (const std::filesystem::path& p : paths) files.push_back(std::make_unique<FileWrite>(p));
  produce([&](const void* data, std::size_t size) {
    for (const auto& f : files) f->append(data, size);
  });
  for (const auto& f : files) f->finish();
  for (const auto& f : files) f->commit();
}

void removeStaleTemporaries(const std::filesystem::path& target) noexcept {
  namespace fs = std::filesystem;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.size() > 9 ||
        pid_text.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const long pid = std::stol(pid_text);
    // Alive (or alive but not ours to signal): its write may be in progress.
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

void removePendingTempFiles() noexcept {
  for (int i = 0; i < kPendingSlots; ++i)
    if (g_slot_state[i].load() == kReady) ::unlink(g_slot_path[i]);
}

PendingTempFile::PendingTempFile(const std::filesystem::path& path) noexcept
    : slot_(registerPending(path.c_str())) {}

PendingTempFile::~PendingTempFile() {
  unregisterPending(slot_);
}

}  // namespace lcpr
