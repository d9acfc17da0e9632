#include "data/StagedFolder.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

constexpr unsigned kRenameExchange = 1u << 1;  // RENAME_EXCHANGE of <linux/fs.h>

/// renameat2(AT_FDCWD, a, AT_FDCWD, b, RENAME_EXCHANGE): glibc 2.36 has no wrapper in every
/// configuration, the system call is there since Linux 3.15.
int exchange(const fs::path& a, const fs::path& b) {
  return static_cast<int>(
      ::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), kRenameExchange));
}

}  // namespace

StagedFolder::StagedFolder(fs::path target) : target_(std::move(target)) {
  if (target_.empty()) throw Error("output folder is empty");
  while (!target_.empty() && !target_.has_filename()) target_ = target_.parent_path();  // "out/" -> "out"
  std::error_code ec;
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw Error::at(target_.string(), "exists and is not a folder");
  if (target_.has_parent_path()) {
    fs::create_directories(target_.parent_path(), ec);
    if (ec) throw Error::at(target_.parent_path().string(), "cannot create the folder: " + ec.message());
  }
  removeStaleTemporaries(target_);
  staging_ = target_.string() + ".tmp." + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw Error::at(target_.string(), "cannot create the staging folder " + staging_.string() + ": " +
                                          (ec ? ec.message() : std::string("it exists")));
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::commit(const std::function<bool(const std::string&)>& old_output) {
  std::error_code ec;
  if (!fs::exists(target_, ec)) {
    if (::rename(staging_.c_str(), target_.c_str()) != 0)
      throw Error::at(target_.string(),
                      std::string("cannot move the new outputs into place: ") + std::strerror(errno));
    committed_ = true;
    return;
  }
  if (exchange(staging_, target_) != 0)
    throw Error::at(target_.string(), std::string("cannot swap the new outputs in (") + std::strerror(errno) +
                                          "); the previous ones are intact");
  committed_ = true;
  // staging_ now holds the old set: keep what the new set does not replace, drop the rest.
  for (fs::directory_iterator it(staging_, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path to = target_ / it->path().filename();
    if (old_output && old_output(it->path().filename().string())) continue;
    std::error_code exists;
    if (!fs::exists(to, exists)) fs::rename(it->path(), to, exists);
  }
  fs::remove_all(staging_, ec);
}

}  // namespace lcpr
