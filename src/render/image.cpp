#include "conformod/render/image.h"

#include <cairo.h>
#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "render_internal.h"

namespace conformod {
namespace render_detail {

void checkOptions(const RenderOptions& options) {
  if (options.width < 16 || options.width > 16384)
    throw InvalidInputError("image width " + std::to_string(options.width) + " is out of range 16..16384");
  if (!(options.maxAspect >= 0.1 && options.maxAspect <= 10))
    throw InvalidInputError("maximum aspect ratio must be in 0.1..10");
  if (options.supersampling < 1 || options.supersampling > 4)
    throw InvalidInputError("supersampling must be in 1..4");
}

RgbaImage imageFromSurface(cairo_surface_t* surface) {
  cairo_surface_flush(surface);
  const int w = cairo_image_surface_get_width(surface);
  const int h = cairo_image_surface_get_height(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const bool hasAlpha = cairo_image_surface_get_format(surface) == CAIRO_FORMAT_ARGB32;
  const unsigned char* data = cairo_image_surface_get_data(surface);
  RgbaImage image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint32_t argb;
      std::memcpy(&argb, data + static_cast<std::size_t>(y) * stride + 4 * x, 4);  // native-endian ARGB
      const unsigned a = hasAlpha ? (argb >> 24) & 0xff : 255;
      unsigned r = (argb >> 16) & 0xff, g = (argb >> 8) & 0xff, b = argb & 0xff;
      if (a != 0 && a != 255) {  // undo premultiplication
        r = std::min(255u, (r * 255 + a / 2) / a);
        g = std::min(255u, (g * 255 + a / 2) / a);
        b = std::min(255u, (b * 255 + a / 2) / a);
      }
      std::uint8_t* p = image.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(r);
      p[1] = static_cast<std::uint8_t>(g);
      p[2] = static_cast<std::uint8_t>(b);
      p[3] = static_cast<std::uint8_t>(a);
    }
  }
  return image;
}

cairo_surface_t* surfaceFromImage(const RgbaImage& image) {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InvalidInputError("cannot allocate a " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                            " image");
  }
  cairo_surface_flush(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      const unsigned a = p[3];
      const unsigned r = (p[0] * a + 127) / 255, g = (p[1] * a + 127) / 255, b = (p[2] * a + 127) / 255;
      const std::uint32_t argb = (a << 24) | (r << 16) | (g << 8) | b;
      std::memcpy(data + static_cast<std::size_t>(y) * stride + 4 * x, &argb, 4);
    }
  }
  cairo_surface_mark_dirty(surface);
  return surface;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

double captionFontSize(int width) { return std::clamp(width / 64.0, 9.0, 48.0); }

int captionBandHeight(const std::string& caption, bool hasLegend, int width) {
  const int lines = static_cast<int>(splitLines(caption).size()) + (hasLegend ? 1 : 0);
  if (lines == 0) return 0;
  const double font = captionFontSize(width);
  return static_cast<int>(std::ceil(font * (1.3 + 1.45 * lines)));
}

#if defined(__SANITIZE_ADDRESS__)
namespace {
// Cairo's toy fonts keep fontconfig patterns and fontconfig keeps its parsed configuration until exit; leak
// checkers report both. In sanitizer builds release them at exit (after every cairo object is gone), as
// cairo_debug_reset_static_data() documents. FcFini comes from the already-loaded fontconfig via dlsym, so the
// library needs no link dependency on it.
struct ReleaseFontCachesAtExit {
  ~ReleaseFontCachesAtExit() {
    cairo_debug_reset_static_data();
    if (auto* fcFini = reinterpret_cast<void (*)()>(dlsym(RTLD_DEFAULT, "FcFini"))) fcFini();
  }
};
}  // namespace
#endif

void selectCaptionFont(cairo_t* cr, bool bold) {
#if defined(__SANITIZE_ADDRESS__)
  static ReleaseFontCachesAtExit release;
#endif
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
}

void drawCaption(cairo_t* cr, const std::string& caption, const std::vector<LegendEntry>& legend, double top,
                 int width) {
  const double font = captionFontSize(width);
  const double lineHeight = 1.45 * font;
  const double left = 0.6 * font;
  cairo_save(cr);
  selectCaptionFont(cr, false);
  cairo_set_font_size(cr, font);
  double baseline = top + 0.4 * font + lineHeight * 0.8;
  for (const std::string& line : splitLines(caption)) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
    cairo_move_to(cr, left, baseline);
    cairo_show_text(cr, line.c_str());
    baseline += lineHeight;
  }
  if (!legend.empty()) {
    double x = left;
    cairo_set_font_size(cr, 0.85 * font);
    for (const LegendEntry& entry : legend) {
      cairo_set_source_rgb(cr, entry.color.r, entry.color.g, entry.color.b);
      cairo_rectangle(cr, x, baseline - 0.65 * font, 1.6 * font, 0.5 * font);
      cairo_fill(cr);
      x += 2.0 * font;
      cairo_set_source_rgb(cr, 0.25, 0.25, 0.28);
      cairo_move_to(cr, x, baseline);
      cairo_show_text(cr, entry.label.c_str());
      cairo_text_extents_t extents;
      cairo_text_extents(cr, entry.label.c_str(), &extents);
      x += extents.x_advance + 1.2 * font;
    }
  }
  cairo_restore(cr);
}

}  // namespace render_detail

cairo_status_t render_detail::appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

RgbaImage readPng(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InvalidInputError(path + ": no such file");
  cairo_surface_t* surface = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InvalidInputError(path + ": not a readable PNG (" + cairo_status_to_string(status) + ")");
  }
  RgbaImage image = render_detail::imageFromSurface(surface);
  cairo_surface_destroy(surface);
  return image;
}

void writePng(const RgbaImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    throw InvalidInputError(path + ": cannot write an empty or inconsistent image");
  cairo_surface_t* surface = render_detail::surfaceFromImage(image);
  std::string bytes;
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, render_detail::appendToString, &bytes);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InvalidInputError(path + ": PNG encoding failed (" + cairo_status_to_string(status) + ")");
  writeFileAtomically(path, bytes);
}

}  // namespace conformod
