#include "conformod/file_checks.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "conformod/errors.h"

namespace conformod {

namespace {

const char* kindOfFile(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

RegularFile::RegularFile(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // a FIFO must not block the open
  if (fd_ < 0) {
    const int error = errno;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))  // e.g. a socket: ENXIO
      throw InvalidInputError(path + ": not a regular file");
    errno = error;
    if (errno == ENOENT) throw InvalidInputError(path + ": no such file");
    throw InvalidInputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw InvalidInputError(path + ": not a regular file");
  }
  size_ = static_cast<std::size_t>(st.st_size);
}

RegularFile::~RegularFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::string outputDestination(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path target = fs::absolute(fs::path(path), ec).lexically_normal();
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {  // also a link to nothing yet
    if (hops == 40) throw InvalidInputError(path + ": too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) throw InvalidInputError(path + ": cannot resolve the symbolic link (" + ec.message() + ")");
    target = (next.is_absolute() ? next : target.parent_path() / next).lexically_normal();
  }
  struct stat st {};
  if (::lstat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InvalidInputError(path + ": exists and is not a regular file (" + kindOfFile(st.st_mode) + ")");
  return target.string();
}

}  // namespace conformod
