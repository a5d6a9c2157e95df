#pragma once
/// \file file_checks.h
/// What every entry point checks before it opens a file (docs/security.md, "Inputs" and "Outputs"): inputs are
/// regular files, opened without blocking (a FIFO, a device or /dev/zero never reaches a reader or a hash);
/// outputs replace only regular files (never a device, a FIFO, a socket or a directory).

#include <cstddef>
#include <string>

namespace conformod {

/// A regular file open for reading (closed on destruction).
class RegularFile {
 public:
  /// \throw InvalidInputError "PATH: not a regular file" (a directory, FIFO, device, socket), or naming why it
  /// cannot be opened. Opening never blocks (O_NONBLOCK, so a FIFO without a writer cannot hang it).
  explicit RegularFile(const std::string& path);
  ~RegularFile();
  RegularFile(const RegularFile&) = delete;
  RegularFile& operator=(const RegularFile&) = delete;
  int descriptor() const { return fd_; }
  /// Bytes in the file when it was opened.
  std::size_t size() const { return size_; }

 private:
  int fd_ = -1;
  std::size_t size_ = 0;
};

/// The file that writing `path` will replace: `path` with its symbolic links resolved (once, here), after
/// checking that nothing is there yet or a regular file is.
/// \throw InvalidInputError "PATH: exists and is not a regular file (a FIFO)" (also for a symbolic link to one).
std::string outputDestination(const std::string& path);

}  // namespace conformod
