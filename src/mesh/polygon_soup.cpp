#include "conformod/mesh/polygon_soup.h"

// Opening a file and choosing its reader by extension; the readers themselves are in read_obj.cpp,
// read_off.cpp, read_ply.cpp and read_stl.cpp (mesh_readers.h says why they are written here).

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <thread>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "conformod/errors.h"
#include "conformod/file_checks.h"
#include "huge_pages.h"
#include "mesh_readers.h"
#include "reader_tokens.h"

namespace conformod {
namespace detail {

PolygonSoup withPoints(PolygonSoup&& soup, const std::vector<double>& coords) {
  const Eigen::Index n = static_cast<Eigen::Index>(coords.size() / 3);
  soup.points.resize(n, 3);
  adviseHugePages(soup.points.data(), sizeof(double) * soup.points.size());
  soup.points = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coords.data(), n, 3);
  return std::move(soup);
}

void requireNonEmpty(const Failer& fail, std::size_t nVertices, std::size_t nPolygons) {
  if (nVertices == 0 && nPolygons == 0) fail("file contains no vertices and no faces (not a mesh?)");
  if (nPolygons == 0) fail("file contains no faces");
}

}  // namespace detail

namespace {

/// A whole regular file, read-only: mapped, or read into memory where mapping is not possible. Its pages are
/// populated ahead of the reader (on small VMs far cheaper than faulting them one by one): the first
/// kPopulateChunk at once, the rest by a helper thread chunk by chunk, which stops when the reader is done,
/// so a file whose first line is already wrong is not read whole.
class FileBytes {
 public:
  static constexpr std::size_t kPopulateChunk = std::size_t{32} << 20;

  explicit FileBytes(const std::string& path) {
    const RegularFile file(path);
    const int fd = file.descriptor();
    size_ = file.size();
    if (size_ == 0) throw InvalidInputError(path + ": file is empty");
    const std::size_t size = size_;
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | (size <= kPopulateChunk ? MAP_POPULATE : 0), fd, 0);
    if (p != MAP_FAILED) {
      mapped_ = static_cast<const char*>(p);
      if (size > kPopulateChunk) {
        populate(0);
        populator_ = std::thread([this] {
          for (std::size_t at = kPopulateChunk; at < size_ && !done_.load(std::memory_order_relaxed); at += kPopulateChunk)
            populate(at);
        });
      }
    } else {
      copy_.resize(size);
      std::size_t done = 0;
      while (done < size) {
        const ssize_t n = ::read(fd, copy_.data() + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw InvalidInputError(path + ": read error");
        done += static_cast<std::size_t>(n);
      }
    }
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes() {
    done_ = true;
    if (populator_.joinable()) populator_.join();
    if (mapped_) ::munmap(const_cast<char*>(mapped_), size_);
  }
  std::string_view view() const { return mapped_ ? std::string_view(mapped_, size_) : std::string_view(copy_); }

 private:
  /// Page tables for [at, at + kPopulateChunk): the file's pages read in, as MAP_POPULATE would.
  void populate(std::size_t at) const {
    const std::size_t length = std::min(kPopulateChunk, size_ - at);
    if (::madvise(const_cast<char*>(mapped_) + at, length, MADV_POPULATE_READ) != 0)
      ::madvise(const_cast<char*>(mapped_) + at, length, MADV_WILLNEED);  // kernels before 5.14: read-ahead only
  }

  std::size_t size_ = 0;
  const char* mapped_ = nullptr;
  std::string copy_;
  std::atomic<bool> done_{false};
  std::thread populator_;
};

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

PolygonSoup readPolygonSoup(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InvalidInputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a mesh file");
  const std::string ext = lowerExtension(path);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    throw InvalidInputError(path + ": unsupported file extension '" + ext + "' (expected .obj, .off, .ply or .stl)");
  const FileBytes data(path);  // refuses non-regular and empty files
  return readPolygonSoupFromBytes(data.view(), ext, path);
}

PolygonSoup readPolygonSoupFromBytes(std::string_view bytes, const std::string& extension, const std::string& name) {
  std::string ext = extension;
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string_view text = bytes;
  if (ext != ".stl" && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  const detail::Failer fail(name);
  if (text.empty()) fail("file is empty");
  if (ext == ".obj") return detail::readObj(fail, text);
  if (ext == ".off") return detail::readOff(fail, text);
  if (ext == ".ply") return detail::readPly(fail, text);
  if (ext == ".stl") return detail::readStl(fail, text);
  fail("unsupported file extension '" + detail::printable(ext) + "' (expected .obj, .off, .ply or .stl)");
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  const fs::path target(outputDestination(path));  // never replaces a device, FIFO or socket
  const fs::path tmp = target.parent_path() / (".~" + target.filename().string() + "." + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InvalidInputError(path + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InvalidInputError(path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  try {
    (void)outputDestination(target.string());  // still a regular file (or nothing) just before the rename
  } catch (const InvalidInputError&) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InvalidInputError(path + ": cannot write (" + ec.message() + ")");
  }
}

void writeObj(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
              const Eigen::MatrixX2d* uv, const std::string& mtlLib, const std::string& material) {
  std::ostringstream s;
  s.precision(17);
  s << "# written by conformod\n";
  if (!mtlLib.empty()) s << "mtllib " << mtlLib << "\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) s << "v " << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  if (uv)
    for (Eigen::Index i = 0; i < uv->rows(); ++i) s << "vt " << (*uv)(i, 0) << ' ' << (*uv)(i, 1) << '\n';
  if (!material.empty()) s << "usemtl " << material << "\n";
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    s << 'f';
    for (int k = 0; k < 3; ++k) {
      s << ' ' << F(f, k) + 1;
      if (uv) s << '/' << F(f, k) + 1;
    }
    s << '\n';
  }
  writeFileAtomically(path, s.str());
}

}  // namespace conformod
