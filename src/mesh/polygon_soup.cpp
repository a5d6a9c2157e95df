#include "conformod/mesh/polygon_soup.h"

// Opening a file and choosing its reader by extension; the readers themselves are in read_obj.cpp,
// read_off.cpp, read_ply.cpp and read_stl.cpp (mesh_readers.h says why they are written here).

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "conformod/errors.h"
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

/// A whole regular file, read-only: mapped (and populated in one call, which on small VMs is far cheaper
/// than faulting a buffer page by page), or read into memory where mapping is not possible.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // a FIFO must not block the open
    if (fd < 0) throw InvalidInputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InvalidInputError(path + ": not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ == 0) {
      ::close(fd);
      throw InvalidInputError(path + ": file is empty");
    }
    const std::size_t size = size_;
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      mapped_ = static_cast<const char*>(p);
    } else {
      copy_.resize(size);
      std::size_t done = 0;
      while (done < size) {
        const ssize_t n = ::read(fd, copy_.data() + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          ::close(fd);
          throw InvalidInputError(path + ": read error");
        }
        done += static_cast<std::size_t>(n);
      }
    }
    ::close(fd);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes() {
    if (mapped_) ::munmap(const_cast<char*>(mapped_), size_);
  }
  std::string_view view() const { return mapped_ ? std::string_view(mapped_, size_) : std::string_view(copy_); }

 private:
  std::size_t size_ = 0;
  const char* mapped_ = nullptr;
  std::string copy_;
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
  const fs::path target(path);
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
