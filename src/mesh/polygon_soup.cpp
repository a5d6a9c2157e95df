#include "conformod/mesh/polygon_soup.h"

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "conformod/errors.h"

namespace conformod {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string fileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

PolygonSoup readPolygonSoup(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InvalidInputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a mesh file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InvalidInputError(path + ": cannot open for reading");
  }
  if (fs::file_size(path, ec) == 0) throw InvalidInputError(path + ": file is empty");

  const std::string ext = lowerExtension(path);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  try {
    if (ext == ".obj") ok = CGAL::IO::read_OBJ(path, points, polygons);
    else if (ext == ".off") ok = CGAL::IO::read_OFF(path, points, polygons);
    else if (ext == ".ply") ok = CGAL::IO::read_PLY(path, points, polygons);
    else if (ext == ".stl") ok = CGAL::IO::read_STL(path, points, polygons);
    else
      throw InvalidInputError(path + ": unsupported file extension '" + ext + "' (expected .obj, .off, .ply or .stl)");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InvalidInputError(path + ": cannot parse " + ext.substr(1) + " file (" + e.what() + ")");
  }
  if (!ok) throw InvalidInputError(path + ": cannot parse as " + ext.substr(1) + " (corrupt or truncated file?)");
  if (polygons.empty()) throw InvalidInputError(path + ": file contains no faces");

  PolygonSoup soup;
  soup.points.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    soup.points.row(static_cast<Eigen::Index>(i)) << points[i].x(), points[i].y(), points[i].z();
  soup.polygons.reserve(polygons.size());
  const std::size_t n = points.size();
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& poly = polygons[f];
    std::vector<int> p;
    p.reserve(poly.size());
    for (std::size_t idx : poly) {
      if (idx >= n)
        throw InvalidInputError(fileName(path) + ": face " + std::to_string(f) + " references vertex " +
                                std::to_string(static_cast<long long>(idx)) + " but the file has only " +
                                std::to_string(n) + " vertices");
      p.push_back(static_cast<int>(idx));
    }
    soup.polygons.push_back(std::move(p));
  }
  return soup;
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
