#include "conformod/render/surface_render.h"

#include <cairo.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "conformod/errors.h"
#include "render_internal.h"

namespace conformod {
namespace {

void validate(const SurfaceScene& scene) {
  const Eigen::Index n = scene.V.rows();
  if (n == 0 || scene.F.rows() == 0) throw InvalidInputError("surface scene has no vertices or no faces");
  if (!scene.V.allFinite()) throw InvalidInputError("surface scene has non-finite positions");
  if (scene.F.minCoeff() < 0 || scene.F.maxCoeff() >= n)
    throw InvalidInputError("surface scene has a face index out of range 0.." + std::to_string(n - 1));
  if (scene.uv.rows() != 0 && scene.uv.rows() != n)
    throw InvalidInputError("surface scene has " + std::to_string(scene.uv.rows()) + " uv rows for " +
                            std::to_string(n) + " vertices");
  if (scene.uv.rows() != 0 && !scene.uv.allFinite()) throw InvalidInputError("surface scene has non-finite uv");
  for (const Eigen::VectorXd& f : scene.isoFunctions)
    if (f.size() != n || !f.allFinite())
      throw InvalidInputError("surface scene has an iso-line function that is not one finite value per vertex");
  if (!scene.isoPeriods.empty() && scene.isoPeriods.size() != scene.isoFunctions.size())
    throw InvalidInputError("surface scene: isoPeriods must be empty or have one entry per iso-line function");
  if (scene.isoLines < 0) throw InvalidInputError("surface scene: the number of iso-lines must be >= 0");
  if (!(scene.checkerSize > 0) || !std::isfinite(scene.checkerSize))
    throw InvalidInputError("surface scene: checker size must be positive");
  if (scene.polarSectors <= 0 || scene.polarSectors % 2 != 0)
    throw InvalidInputError("surface scene: the number of polar sectors must be a positive even number");
}

// Orthographic camera: screen x = right·(p - center), screen y = up·(p - center), depth = forward·(p - center).
struct Camera {
  Eigen::Vector3d center, right, up, forward;
};

Camera fitCamera(const SurfaceScene& scene, const RenderOptions& options) {
  Camera cam;
  cam.center = 0.5 * (scene.V.colwise().minCoeff() + scene.V.colwise().maxCoeff()).transpose();
  Eigen::Vector3d forward;
  bool automatic = !options.viewDirection.has_value();
  if (!automatic) {
    forward = *options.viewDirection;
    if (!forward.allFinite() || forward.norm() == 0) throw InvalidInputError("view direction must be a non-zero vector");
    forward.normalize();
  } else {
    Eigen::Vector3d normalSum = Eigen::Vector3d::Zero();
    double areaSum = 0;
    for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
      const Eigen::Vector3d a = scene.V.row(scene.F(f, 0)), b = scene.V.row(scene.F(f, 1)), c = scene.V.row(scene.F(f, 2));
      const Eigen::Vector3d n = (b - a).cross(c - a);
      normalSum += n;
      areaSum += n.norm();
    }
    if (areaSum > 0 && normalSum.norm() > 0.15 * areaSum) {
      forward = -normalSum.normalized();  // look against the mean normal: the surface faces the camera
    } else {
      // Nearly closed or strongly curved: look along the axis of least spread.
      const Eigen::MatrixX3d centered = scene.V.rowwise() - scene.V.colwise().mean();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(centered.transpose() * centered);  // least spread
      forward = eig.eigenvectors().col(0);
      if (forward.sum() > 0) forward = -forward;
    }
  }
  // Up: world +y (the usual convention of mesh files) unless given; +z, then +x, when +y is nearly the view axis.
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (options.upDirection) {
    up = *options.upDirection;
    if (!up.allFinite() || up.norm() == 0) throw InvalidInputError("up direction must be a non-zero vector");
    up.normalize();
  }
  if (std::abs(up.dot(forward)) > 0.9) up = std::abs(forward.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  if (automatic && options.tiltDegrees != 0) {
    // Three-quarter view: turn about the up axis, then look slightly down.
    const double t = options.tiltDegrees * M_PI / 180;
    forward = Eigen::AngleAxisd(t, up) * forward;
    forward = (forward - std::sin(0.5 * t) * up).normalized();
  }
  cam.forward = forward;
  cam.up = (up - up.dot(forward) * forward).normalized();
  cam.right = cam.up.cross(-cam.forward);
  return cam;
}

Rgb checkerColor(const SurfaceScene& scene, double u, double v) {
  long long i, j;
  if (scene.checker == SurfaceScene::Checker::Cartesian) {
    i = static_cast<long long>(std::floor(u / scene.checkerSize));
    j = static_cast<long long>(std::floor(v / scene.checkerSize));
  } else {
    const double rho = std::hypot(u, v);
    if (!(rho > 0)) return kCheckerLight;
    const double step = 2 * M_PI / scene.polarSectors;
    i = static_cast<long long>(std::floor(std::atan2(v, u) / step));
    j = static_cast<long long>(std::floor(std::log(rho) / step));
  }
  return ((i + j) % 2 + 2) % 2 == 0 ? kCheckerLight : kCheckerDark;
}

constexpr Rgb kIsoColors[] = {{0.80, 0.08, 0.08}, {0.08, 0.08, 0.10}, {0.10, 0.55, 0.15}, {0.55, 0.20, 0.70}};

struct IsoSpec {
  double base = 0;     ///< level offset
  double spacing = 1;  ///< distance between levels
  int firstLevel = 1, lastLevel = 0;  ///< drawn level indices (single-valued); ignored when periodic
  double period = 0;
};

}  // namespace

RgbaImage renderSurface(const SurfaceScene& scene, const RenderOptions& options) {
  render_detail::checkOptions(options);
  validate(scene);
  const Camera cam = fitCamera(scene, options);
  const Eigen::Index nV = scene.V.rows(), nF = scene.F.rows();

  Eigen::MatrixX3d screen(nV, 3);  // (x, y, depth) in world units
  for (Eigen::Index v = 0; v < nV; ++v) {
    const Eigen::Vector3d p = scene.V.row(v).transpose() - cam.center;
    screen.row(v) << p.dot(cam.right), p.dot(cam.up), p.dot(cam.forward);
  }
  const Eigen::Vector3d lo = screen.colwise().minCoeff(), hi = screen.colwise().maxCoeff();
  const double extent = std::max((hi - lo).head<2>().maxCoeff(), 1e-300);
  const double bw = std::max(hi.x() - lo.x(), 1e-3 * extent), bh = std::max(hi.y() - lo.y(), 1e-3 * extent);
  const int W = options.width;
  const double margin = 0.04 * W;
  double scale = (W - 2 * margin) / bw;
  if (bh * scale + 2 * margin > options.maxAspect * W) scale = (options.maxAspect * W - 2 * margin) / bh;
  const int contentHeight = static_cast<int>(std::ceil(bh * scale + 2 * margin));
  const int ss = options.supersampling;
  const int sw = W * ss, sh = contentHeight * ss;
  const double sscale = scale * ss;
  const double ox = 0.5 * sw - sscale * 0.5 * (lo.x() + hi.x());
  const double oy = 0.5 * sh + sscale * 0.5 * (lo.y() + hi.y());

  // Vertex normals: area-weighted face normals (Gouraud interpolation of normals, shaded per sample).
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(nV, 3);
  for (Eigen::Index f = 0; f < nF; ++f) {
    const Eigen::Vector3d a = scene.V.row(scene.F(f, 0)), b = scene.V.row(scene.F(f, 1)), c = scene.V.row(scene.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();
    for (int k = 0; k < 3; ++k) normals.row(scene.F(f, k)) += n;
  }
  for (Eigen::Index v = 0; v < nV; ++v) {
    const double len = normals.row(v).norm();
    if (len > 0) normals.row(v) /= len;
  }
  const Eigen::Vector3d toViewer = -cam.forward;
  const Eigen::Vector3d light = (toViewer + 0.35 * cam.up + 0.25 * cam.right).normalized();
  const Eigen::Vector3d halfway = (light + toViewer).normalized();

  const bool textured = scene.uv.rows() == nV;
  const int nIso = scene.isoLines > 0 ? static_cast<int>(scene.isoFunctions.size()) : 0;
  std::vector<IsoSpec> iso(nIso);
  for (int k = 0; k < nIso; ++k) {
    IsoSpec& s = iso[k];
    s.period = scene.isoPeriods.empty() ? 0 : scene.isoPeriods[k];
    if (s.period > 0) {
      s.spacing = s.period / scene.isoLines;
    } else {
      const double fmin = scene.isoFunctions[k].minCoeff(), fmax = scene.isoFunctions[k].maxCoeff();
      s.base = fmin;
      s.spacing = fmax > fmin ? (fmax - fmin) / scene.isoLines : 1;
      s.lastLevel = fmax > fmin ? scene.isoLines - 1 : 0;
    }
  }

  std::vector<float> depth(static_cast<std::size_t>(sw) * sh, std::numeric_limits<float>::infinity());
  std::vector<float> color(static_cast<std::size_t>(sw) * sh * 3, 1.0f);
  const double lineHalfWidth = 0.85 * ss;  // iso-lines about 1.7 output pixels wide

  for (Eigen::Index f = 0; f < nF; ++f) {
    const int i0 = scene.F(f, 0), i1 = scene.F(f, 1), i2 = scene.F(f, 2);
    const double x0 = ox + sscale * screen(i0, 0), y0 = oy - sscale * screen(i0, 1);
    const double x1 = ox + sscale * screen(i1, 0), y1 = oy - sscale * screen(i1, 1);
    const double x2 = ox + sscale * screen(i2, 0), y2 = oy - sscale * screen(i2, 1);
    const double area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (std::abs(area2) < 1e-12) continue;
    const int xmin = std::max(0, static_cast<int>(std::floor(std::min({x0, x1, x2}))));
    const int xmax = std::min(sw - 1, static_cast<int>(std::ceil(std::max({x0, x1, x2}))));
    const int ymin = std::max(0, static_cast<int>(std::floor(std::min({y0, y1, y2}))));
    const int ymax = std::min(sh - 1, static_cast<int>(std::ceil(std::max({y0, y1, y2}))));
    if (xmin > xmax || ymin > ymax) continue;

    const Eigen::Vector3d a = scene.V.row(i0), b = scene.V.row(i1), c = scene.V.row(i2);
    const bool front = (b - a).cross(c - a).dot(toViewer) >= 0;
    const double z0 = screen(i0, 2), z1 = screen(i1, 2), z2 = screen(i2, 2);

    // Per-face iso data: values unwrapped for periodic functions, screen-space gradient (levels per sample).
    struct FaceIso {
      double v0, d1, d2, gradNorm;
    };
    std::vector<FaceIso> faceIso(nIso);
    for (int k = 0; k < nIso; ++k) {
      const Eigen::VectorXd& fn = scene.isoFunctions[k];
      double v0 = fn[i0], d1 = fn[i1] - v0, d2 = fn[i2] - v0;
      if (iso[k].period > 0) {
        d1 = std::remainder(d1, iso[k].period);
        d2 = std::remainder(d2, iso[k].period);
      }
      // φ = v0 + λ1 d1 + λ2 d2 with ∇λ1 = (y2-y0, -(x2-x0))/A, ∇λ2 = (-(y1-y0), x1-x0)/A.
      const double gx = (d1 * (y2 - y0) - d2 * (y1 - y0)) / area2;
      const double gy = (-d1 * (x2 - x0) + d2 * (x1 - x0)) / area2;
      faceIso[k] = {v0, d1, d2, std::hypot(gx, gy)};
    }

    for (int y = ymin; y <= ymax; ++y) {
      const double py = y + 0.5;
      for (int x = xmin; x <= xmax; ++x) {
        const double px = x + 0.5;
        const double l1 = ((px - x0) * (y2 - y0) - (x2 - x0) * (py - y0)) / area2;
        const double l2 = ((x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)) / area2;
        const double l0 = 1 - l1 - l2;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        const std::size_t idx = static_cast<std::size_t>(y) * sw + x;
        const double z = l0 * z0 + l1 * z1 + l2 * z2;
        if (!(z < depth[idx])) continue;
        depth[idx] = static_cast<float>(z);

        Rgb base{0.80, 0.80, 0.80};
        if (textured)
          base = checkerColor(scene, l0 * scene.uv(i0, 0) + l1 * scene.uv(i1, 0) + l2 * scene.uv(i2, 0),
                              l0 * scene.uv(i0, 1) + l1 * scene.uv(i1, 1) + l2 * scene.uv(i2, 1));
        for (int k = 0; k < nIso; ++k) {
          const FaceIso& fi = faceIso[k];
          if (!(fi.gradNorm > 0)) continue;
          const double value = fi.v0 + l1 * fi.d1 + l2 * fi.d2;
          const double t = (value - iso[k].base) / iso[k].spacing;
          const double level = std::round(t);
          if (iso[k].period <= 0 && (level < iso[k].firstLevel || level > iso[k].lastLevel)) continue;
          const double distance = std::abs(t - level) * iso[k].spacing / fi.gradNorm;  // in samples
          const double coverage = std::clamp(lineHalfWidth + 0.5 - distance, 0.0, 1.0);
          if (coverage <= 0) continue;
          const Rgb& ic = kIsoColors[k % 4];
          base = {base.r + coverage * (ic.r - base.r), base.g + coverage * (ic.g - base.g), base.b + coverage * (ic.b - base.b)};
        }

        Eigen::Vector3d n = l0 * normals.row(i0) + l1 * normals.row(i1) + l2 * normals.row(i2);
        if (n.squaredNorm() == 0) n = (b - a).cross(c - a);
        n.normalize();
        if (n.dot(toViewer) < 0) n = -n;  // two-sided lighting
        const double diffuse = std::max(0.0, n.dot(light));
        const double specular = front ? 0.18 * std::pow(std::max(0.0, n.dot(halfway)), 48) : 0;
        double shade = 0.30 + 0.70 * diffuse;
        if (!front) shade *= 0.55;  // the inside of the surface, seen through a hole or past a fold
        color[3 * idx + 0] = static_cast<float>(base.r * shade + specular);
        color[3 * idx + 1] = static_cast<float>(base.g * shade + specular);
        color[3 * idx + 2] = static_cast<float>(base.b * shade + specular);
      }
    }
  }

  const int captionHeight =
      options.drawCaption ? render_detail::captionBandHeight(scene.caption, false, W) : 0;
  RgbaImage image(W, contentHeight + captionHeight);
  const double inv = 1.0 / (ss * ss);
  for (int y = 0; y < contentHeight; ++y)
    for (int x = 0; x < W; ++x) {
      double sum[3] = {0, 0, 0};
      for (int dy = 0; dy < ss; ++dy)
        for (int dx = 0; dx < ss; ++dx) {
          const std::size_t idx = static_cast<std::size_t>(y * ss + dy) * sw + (x * ss + dx);
          for (int ch = 0; ch < 3; ++ch) sum[ch] += color[3 * idx + ch];
        }
      std::uint8_t* p = image.pixel(x, y);
      for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<std::uint8_t>(std::lround(std::clamp(sum[ch] * inv, 0.0, 1.0) * 255));
      p[3] = 255;
    }
  if (captionHeight == 0) return image;

  cairo_surface_t* surface = render_detail::surfaceFromImage(image);
  cairo_t* cr = cairo_create(surface);
  render_detail::drawCaption(cr, scene.caption, {}, contentHeight, W);
  cairo_destroy(cr);
  RgbaImage result = render_detail::imageFromSurface(surface);
  cairo_surface_destroy(surface);
  return result;
}

void writeSurfacePng(const SurfaceScene& scene, const std::string& path, const RenderOptions& options) {
  writePng(renderSurface(scene, options), path);
}

}  // namespace conformod
