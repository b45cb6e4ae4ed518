#include "porelab/output_dir.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <ctime>

#include "porelab/types.h"

namespace porelab {
namespace {

std::string reason() { return std::strerror(errno); }

void write_all(int fd, const std::string& text, const std::filesystem::path& path) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) throw Error(fmt::format("cannot write '{}': {}", path.string(), reason()));
    done += static_cast<size_t>(w);
  }
}

std::string read_small(int fd) {
  std::string s(512, '\0');
  const ssize_t n = ::pread(fd, s.data(), s.size(), 0);
  s.resize(n > 0 ? static_cast<size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
}

}  // namespace

void sync_path(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(fmt::format("cannot open '{}' to sync it: {}", path.string(), reason()));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL) throw Error(fmt::format("cannot sync '{}': {}", path.string(), std::strerror(err)));
}

TempPath::TempPath(const std::filesystem::path& target) : target_(target) {
  std::string name = target.string() + ".XXXXXX";
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw Error(fmt::format("cannot create a temporary file beside '{}': {}", target.string(), reason()));
  // mkstemp makes it 0600; the file it becomes gets the usual mode (0666 less the umask)
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  path_ = name;
}

TempPath::~TempPath() {
  if (!committed_) ::unlink(path_.c_str());
}

void TempPath::commit() {
  sync_path(path_);
  if (::rename(path_.c_str(), target_.c_str()) != 0)
    throw Error(fmt::format("cannot replace '{}' with '{}': {}", target_.string(), path_.string(), reason()));
  committed_ = true;
  const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  sync_path(dir);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  TempPath tmp(path);
  const int fd = ::open(tmp.path().c_str(), O_WRONLY | O_TRUNC | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) throw Error(fmt::format("cannot write '{}': {}", tmp.path().string(), reason()));
  try {
    write_all(fd, text, path);
    if (::fsync(fd) != 0) throw Error(fmt::format("cannot write '{}': {}", path.string(), reason()));
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) throw Error(fmt::format("cannot write '{}': {}", path.string(), reason()));
  tmp.commit();
}

OutputDir::OutputDir(std::filesystem::path dir, const std::vector<std::string>& outputs, bool overwrite,
                     const std::vector<std::filesystem::path>& keep)
    : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw Error(fmt::format("cannot create output directory '{}': {}", dir_.string(), ec.message()));
  const std::filesystem::path lock = dir_ / ".porelab.lock";
  // Create the lock, or open the one there; either way it is ours only once flock succeeds and
  // the file we hold is still the one at the path (a finishing run unlinks its lock).
  for (int attempt = 0; attempt < 5; ++attempt) {
    int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno == EEXIST) fd = ::open(lock.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      if (errno == ENOENT) continue;  // released between the two opens
      if (errno == ELOOP) throw Error(fmt::format("'{}' is a symbolic link; refusing to use it as the run's lock", lock.string()));
      throw Error(fmt::format("cannot create the lock '{}': {}", lock.string(), reason()));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = read_small(fd);
      ::close(fd);
      throw Error(fmt::format("output directory '{}' is in use by another run ({}); wait for it or choose another --out", dir_.string(),
                              holder.empty() ? "lock " + lock.string() : holder));
    }
    struct stat held {}, at {};
    if (::fstat(fd, &held) != 0 || ::lstat(lock.c_str(), &at) != 0 || held.st_ino != at.st_ino || held.st_dev != at.st_dev ||
        !S_ISREG(at.st_mode)) {
      ::close(fd);
      continue;
    }
    char host[HOST_NAME_MAX + 1] = {};
    ::gethostname(host, sizeof host - 1);
    const std::string who = fmt::format("process {} on {} since {}", ::getpid(), host, static_cast<long long>(std::time(nullptr)));
    if (::ftruncate(fd, 0) != 0) {
      ::close(fd);
      throw Error(fmt::format("cannot write the lock '{}': {}", lock.string(), reason()));
    }
    try {
      write_all(fd, who + "\n", lock);
    } catch (...) {
      ::close(fd);
      throw;
    }
    lock_fd_ = fd;
    break;
  }
  if (lock_fd_ < 0) throw Error(fmt::format("cannot take the lock '{}': it changes under us (another run is starting there)", lock.string()));

  std::vector<std::filesystem::path> present;
  for (const auto& name : outputs)
    if (std::filesystem::symlink_status(dir_ / name, ec).type() != std::filesystem::file_type::not_found) present.push_back(dir_ / name);
  if (!present.empty() && !overwrite) {
    std::string list;
    for (const auto& p : present) list += (list.empty() ? "" : ", ") + p.filename().string();
    ::unlink(lock.c_str());
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw Error(fmt::format("output directory '{}' holds an earlier run ({}); give --overwrite to replace it, or choose another --out",
                            dir_.string(), list));
  }
  for (const auto& p : present) {
    bool kept = false;
    for (const auto& k : keep) kept = kept || std::filesystem::equivalent(p, k, ec);
    if (!kept && ::unlink(p.c_str()) != 0 && errno != ENOENT)
      throw Error(fmt::format("cannot remove '{}' of the earlier run: {}", p.string(), reason()));
  }
}

OutputDir::~OutputDir() {
  if (lock_fd_ < 0) return;
  ::unlink((dir_ / ".porelab.lock").c_str());
  ::close(lock_fd_);
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace porelab
