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
  for (const SurfacePath& path : scene.paths)
    for (const auto& e : path.edges)
      if (e[0] < 0 || e[0] >= n || e[1] < 0 || e[1] >= n)
        throw InvalidInputError("surface scene: path '" + path.label + "' has a vertex out of range");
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

/// Level spacing of each iso-line function (none unless scene.isoLines > 0).
std::vector<IsoSpec> isoSpecs(const SurfaceScene& scene) {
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
  return iso;
}

/// Every vertex in camera coordinates: (x, y, depth) in world units.
Eigen::MatrixX3d cameraCoordinates(const SurfaceScene& scene, const Camera& cam) {
  Eigen::MatrixX3d screen(scene.V.rows(), 3);
  for (Eigen::Index v = 0; v < scene.V.rows(); ++v) {
    const Eigen::Vector3d p = scene.V.row(v).transpose() - cam.center;
    screen.row(v) << p.dot(cam.right), p.dot(cam.up), p.dot(cam.forward);
  }
  return screen;
}

/// Where camera coordinates land in the supersampled picture: sample x = ox + sscale·x, y = oy − sscale·y.
struct Viewport {
  int width = 0, contentHeight = 0;  ///< output pixels (without the caption band)
  int ss = 1, sw = 0, sh = 0;        ///< supersampling factor and sample grid size
  double sscale = 1, ox = 0, oy = 0;
};

/// Fits the drawing into options.width with a 4% margin, its height capped at options.maxAspect · width.
Viewport fitViewport(const Eigen::MatrixX3d& screen, const RenderOptions& options) {
  const Eigen::Vector3d lo = screen.colwise().minCoeff(), hi = screen.colwise().maxCoeff();
  const double extent = std::max((hi - lo).head<2>().maxCoeff(), 1e-300);
  const double bw = std::max(hi.x() - lo.x(), 1e-3 * extent), bh = std::max(hi.y() - lo.y(), 1e-3 * extent);
  Viewport vp;
  vp.width = options.width;
  const double margin = 0.04 * vp.width;
  double scale = (vp.width - 2 * margin) / bw;
  if (bh * scale + 2 * margin > options.maxAspect * vp.width) scale = (options.maxAspect * vp.width - 2 * margin) / bh;
  vp.contentHeight = static_cast<int>(std::ceil(bh * scale + 2 * margin));
  vp.ss = options.supersampling;
  vp.sw = vp.width * vp.ss, vp.sh = vp.contentHeight * vp.ss;
  vp.sscale = scale * vp.ss;
  vp.ox = 0.5 * vp.sw - vp.sscale * 0.5 * (lo.x() + hi.x());
  vp.oy = 0.5 * vp.sh + vp.sscale * 0.5 * (lo.y() + hi.y());
  return vp;
}

/// Area-weighted vertex normals (interpolated across each face, shaded per sample).
Eigen::MatrixX3d vertexNormals(const SurfaceScene& scene) {
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(scene.V.rows(), 3);
  for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
    const Eigen::Vector3d a = scene.V.row(scene.F(f, 0)), b = scene.V.row(scene.F(f, 1)), c = scene.V.row(scene.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();
    for (int k = 0; k < 3; ++k) normals.row(scene.F(f, k)) += n;
  }
  for (Eigen::Index v = 0; v < scene.V.rows(); ++v) {
    const double len = normals.row(v).norm();
    if (len > 0) normals.row(v) /= len;
  }
  return normals;
}

/// One light above and right of the viewer; Blinn–Phong highlights.
struct Lighting {
  Eigen::Vector3d toViewer, light, halfway;
  explicit Lighting(const Camera& cam)
      : toViewer(-cam.forward),
        light((toViewer + 0.35 * cam.up + 0.25 * cam.right).normalized()),
        halfway((light + toViewer).normalized()) {}
};

/// Depth and linear colour of every sample (white background).
struct SampleBuffer {
  int sw, sh;
  std::vector<float> depth, color;
  SampleBuffer(int w, int h)
      : sw(w), sh(h), depth(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity()),
        color(static_cast<std::size_t>(w) * h * 3, 1.0f) {}
};

/// One face in sample coordinates, with barycentric coordinates of sample points.
struct ScreenTriangle {
  double x0, y0, x1, y1, x2, y2, area2;
  /// (λ1, λ2) of the point (px, py); λ0 = 1 − λ1 − λ2.
  std::pair<double, double> barycentric(double px, double py) const {
    return {((px - x0) * (y2 - y0) - (x2 - x0) * (py - y0)) / area2,
            ((x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)) / area2};
  }
};

/// An iso-line function on one face: φ = v0 + λ1 d1 + λ2 d2 (unwrapped if periodic), |∇φ| in levels per sample.
struct FaceIso {
  double v0, d1, d2, gradNorm;
};

std::vector<FaceIso> faceIsoData(const SurfaceScene& scene, const std::vector<IsoSpec>& iso, int i0, int i1, int i2,
                                 const ScreenTriangle& t) {
  std::vector<FaceIso> faceIso(iso.size());
  for (std::size_t k = 0; k < iso.size(); ++k) {
    const Eigen::VectorXd& fn = scene.isoFunctions[k];
    double v0 = fn[i0], d1 = fn[i1] - v0, d2 = fn[i2] - v0;
    if (iso[k].period > 0) {
      d1 = std::remainder(d1, iso[k].period);
      d2 = std::remainder(d2, iso[k].period);
    }
    // φ = v0 + λ1 d1 + λ2 d2 with ∇λ1 = (y2-y0, -(x2-x0))/A, ∇λ2 = (-(y1-y0), x1-x0)/A.
    const double gx = (d1 * (t.y2 - t.y0) - d2 * (t.y1 - t.y0)) / t.area2;
    const double gy = (-d1 * (t.x2 - t.x0) + d2 * (t.x1 - t.x0)) / t.area2;
    faceIso[k] = {v0, d1, d2, std::hypot(gx, gy)};
  }
  return faceIso;
}

/// `base` with the iso-lines through the sample (λ1, λ2) blended in, antialiased over lineHalfWidth samples.
Rgb withIsoLines(Rgb base, const std::vector<IsoSpec>& iso, const std::vector<FaceIso>& faceIso, double l1, double l2,
                 double lineHalfWidth) {
  for (std::size_t k = 0; k < iso.size(); ++k) {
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
  return base;
}

/// Everything the per-sample shading of a scene needs.
struct Shader {
  const SurfaceScene& scene;
  const Eigen::MatrixX3d& screen;
  const Eigen::MatrixX3d& normals;
  const Lighting& lighting;
  const std::vector<IsoSpec>& iso;
  double lineHalfWidth;
};

/// Draws face f into the buffer: depth test per sample, checker and iso-lines, two-sided Blinn–Phong shading.
void rasterizeFace(const Shader& sh, const Viewport& vp, Eigen::Index f, SampleBuffer& buffer) {
  const SurfaceScene& scene = sh.scene;
  const int i0 = scene.F(f, 0), i1 = scene.F(f, 1), i2 = scene.F(f, 2);
  ScreenTriangle t{vp.ox + vp.sscale * sh.screen(i0, 0), vp.oy - vp.sscale * sh.screen(i0, 1),
                   vp.ox + vp.sscale * sh.screen(i1, 0), vp.oy - vp.sscale * sh.screen(i1, 1),
                   vp.ox + vp.sscale * sh.screen(i2, 0), vp.oy - vp.sscale * sh.screen(i2, 1), 0};
  t.area2 = (t.x1 - t.x0) * (t.y2 - t.y0) - (t.x2 - t.x0) * (t.y1 - t.y0);
  if (std::abs(t.area2) < 1e-12) return;
  const int xmin = std::max(0, static_cast<int>(std::floor(std::min({t.x0, t.x1, t.x2}))));
  const int xmax = std::min(vp.sw - 1, static_cast<int>(std::ceil(std::max({t.x0, t.x1, t.x2}))));
  const int ymin = std::max(0, static_cast<int>(std::floor(std::min({t.y0, t.y1, t.y2}))));
  const int ymax = std::min(vp.sh - 1, static_cast<int>(std::ceil(std::max({t.y0, t.y1, t.y2}))));
  if (xmin > xmax || ymin > ymax) return;

  const Eigen::Vector3d a = scene.V.row(i0), b = scene.V.row(i1), c = scene.V.row(i2);
  const Eigen::Vector3d& toViewer = sh.lighting.toViewer;
  const bool front = (b - a).cross(c - a).dot(toViewer) >= 0;
  const double z0 = sh.screen(i0, 2), z1 = sh.screen(i1, 2), z2 = sh.screen(i2, 2);
  const std::vector<FaceIso> faceIso = faceIsoData(scene, sh.iso, i0, i1, i2, t);
  const bool textured = scene.uv.rows() == scene.V.rows();

  for (int y = ymin; y <= ymax; ++y) {
    const double py = y + 0.5;
    for (int x = xmin; x <= xmax; ++x) {
      const auto [l1, l2] = t.barycentric(x + 0.5, py);
      const double l0 = 1 - l1 - l2;
      if (l0 < 0 || l1 < 0 || l2 < 0) continue;
      const std::size_t idx = static_cast<std::size_t>(y) * vp.sw + x;
      const double z = l0 * z0 + l1 * z1 + l2 * z2;
      if (!(z < buffer.depth[idx])) continue;
      buffer.depth[idx] = static_cast<float>(z);

      Rgb base{0.80, 0.80, 0.80};
      if (textured)
        base = checkerColor(scene, l0 * scene.uv(i0, 0) + l1 * scene.uv(i1, 0) + l2 * scene.uv(i2, 0),
                            l0 * scene.uv(i0, 1) + l1 * scene.uv(i1, 1) + l2 * scene.uv(i2, 1));
      base = withIsoLines(base, sh.iso, faceIso, l1, l2, sh.lineHalfWidth);

      Eigen::Vector3d n = l0 * sh.normals.row(i0) + l1 * sh.normals.row(i1) + l2 * sh.normals.row(i2);
      if (n.squaredNorm() == 0) n = (b - a).cross(c - a);
      n.normalize();
      if (n.dot(toViewer) < 0) n = -n;  // two-sided lighting
      const double diffuse = std::max(0.0, n.dot(sh.lighting.light));
      const double specular = front ? 0.18 * std::pow(std::max(0.0, n.dot(sh.lighting.halfway)), 48) : 0;
      double shade = 0.30 + 0.70 * diffuse;
      if (!front) shade *= 0.55;  // the inside of the surface, seen through a hole or past a fold
      buffer.color[3 * idx + 0] = static_cast<float>(base.r * shade + specular);
      buffer.color[3 * idx + 1] = static_cast<float>(base.g * shade + specular);
      buffer.color[3 * idx + 2] = static_cast<float>(base.b * shade + specular);
    }
  }
}

/// Draws the scene's paths: each edge a line of `halfWidth` samples, in its colour where the line's depth is within
/// `depthSlack` of the surface drawn there, and blended at kHiddenPathOpacity where the surface covers it (a cycle
/// around the back of a handle stays visible as a faint line).
constexpr double kHiddenPathOpacity = 0.3;

void drawPaths(const SurfaceScene& scene, const Eigen::MatrixX3d& screen, const Viewport& vp, double halfWidth,
               double depthSlack, SampleBuffer& buffer) {
  for (const SurfacePath& path : scene.paths)
    for (const auto& e : path.edges) {
      const double x0 = vp.ox + vp.sscale * screen(e[0], 0), y0 = vp.oy - vp.sscale * screen(e[0], 1);
      const double dx = vp.ox + vp.sscale * screen(e[1], 0) - x0, dy = vp.oy - vp.sscale * screen(e[1], 1) - y0;
      const double z0 = screen(e[0], 2), dz = screen(e[1], 2) - z0, length2 = dx * dx + dy * dy;
      const int xmin = std::max(0, static_cast<int>(std::floor(std::min(x0, x0 + dx) - halfWidth)));
      const int xmax = std::min(vp.sw - 1, static_cast<int>(std::ceil(std::max(x0, x0 + dx) + halfWidth)));
      const int ymin = std::max(0, static_cast<int>(std::floor(std::min(y0, y0 + dy) - halfWidth)));
      const int ymax = std::min(vp.sh - 1, static_cast<int>(std::ceil(std::max(y0, y0 + dy) + halfWidth)));
      for (int y = ymin; y <= ymax; ++y)
        for (int x = xmin; x <= xmax; ++x) {
          const double px = x + 0.5 - x0, py = y + 0.5 - y0;
          const double t = length2 > 0 ? std::clamp((px * dx + py * dy) / length2, 0.0, 1.0) : 0.0;
          if (std::hypot(px - t * dx, py - t * dy) > halfWidth) continue;
          const std::size_t idx = static_cast<std::size_t>(y) * vp.sw + x;
          const double opacity = z0 + t * dz <= buffer.depth[idx] + depthSlack ? 1.0 : kHiddenPathOpacity;
          float* c = &buffer.color[3 * idx];
          c[0] = static_cast<float>(c[0] + opacity * (path.color.r - c[0]));
          c[1] = static_cast<float>(c[1] + opacity * (path.color.g - c[1]));
          c[2] = static_cast<float>(c[2] + opacity * (path.color.b - c[2]));
        }
    }
}

/// Box-filters the samples into an image of vp.width × (vp.contentHeight + extraRows) pixels (the extra rows left
/// for the caption).
RgbaImage downsample(const SampleBuffer& buffer, const Viewport& vp, int extraRows) {
  RgbaImage image(vp.width, vp.contentHeight + extraRows);
  const int ss = vp.ss;
  const double inv = 1.0 / (ss * ss);
  for (int y = 0; y < vp.contentHeight; ++y)
    for (int x = 0; x < vp.width; ++x) {
      double sum[3] = {0, 0, 0};
      for (int dy = 0; dy < ss; ++dy)
        for (int dx = 0; dx < ss; ++dx) {
          const std::size_t idx = static_cast<std::size_t>(y * ss + dy) * buffer.sw + (x * ss + dx);
          for (int ch = 0; ch < 3; ++ch) sum[ch] += buffer.color[3 * idx + ch];
        }
      std::uint8_t* p = image.pixel(x, y);
      for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<std::uint8_t>(std::lround(std::clamp(sum[ch] * inv, 0.0, 1.0) * 255));
      p[3] = 255;
    }
  return image;
}

/// The scene's caption (and the legend of its paths) drawn with Cairo into the band below row `top`.
RgbaImage withCaption(const RgbaImage& image, const std::string& caption,
                      const std::vector<render_detail::LegendEntry>& legend, int top) {
  cairo_surface_t* surface = render_detail::surfaceFromImage(image);
  cairo_t* cr = cairo_create(surface);
  render_detail::drawCaption(cr, caption, legend, top, image.width);
  cairo_destroy(cr);
  RgbaImage result = render_detail::imageFromSurface(surface);
  cairo_surface_destroy(surface);
  return result;
}

}  // namespace

RgbaImage renderSurface(const SurfaceScene& scene, const RenderOptions& options) {
  render_detail::checkOptions(options);
  validate(scene);
  const Camera cam = fitCamera(scene, options);
  const Eigen::MatrixX3d screen = cameraCoordinates(scene, cam);
  const Viewport vp = fitViewport(screen, options);
  const Eigen::MatrixX3d normals = vertexNormals(scene);
  const Lighting lighting(cam);
  const std::vector<IsoSpec> iso = isoSpecs(scene);
  const Shader shader{scene, screen, normals, lighting, iso, 0.85 * vp.ss};  // iso-lines ~1.7 output pixels wide

  SampleBuffer buffer(vp.sw, vp.sh);
  for (Eigen::Index f = 0; f < scene.F.rows(); ++f) rasterizeFace(shader, vp, f, buffer);
  // Paths ~3 output pixels wide; the depth slack is 1.5 % of the picture's extent.
  const double extent = (screen.colwise().maxCoeff() - screen.colwise().minCoeff()).maxCoeff();
  drawPaths(scene, screen, vp, 1.5 * vp.ss, 0.015 * extent, buffer);

  std::vector<render_detail::LegendEntry> legend;
  for (const SurfacePath& path : scene.paths) legend.push_back({path.color, path.label});
  const int captionHeight =
      options.drawCaption ? render_detail::captionBandHeight(scene.caption, !legend.empty(), vp.width) : 0;
  RgbaImage image = downsample(buffer, vp, captionHeight);
  if (captionHeight == 0) return image;
  return withCaption(image, scene.caption, legend, vp.contentHeight);
}

void writeSurfacePng(const SurfaceScene& scene, const std::string& path, const RenderOptions& options) {
  writePng(renderSurface(scene, options), path);
}

}  // namespace conformod
