#pragma once
// Private helpers shared by the renderers (Cairo stays out of the public headers).

#include <cairo.h>

#include <string>
#include <vector>

#include "conformod/render/image.h"
#include "conformod/render/scene.h"

namespace conformod::render_detail {

/// Throws InvalidInputError unless the options are in range.
void checkOptions(const RenderOptions& options);

/// Copies an ARGB32/RGB24 Cairo image surface (premultiplied) into an RgbaImage (not premultiplied).
RgbaImage imageFromSurface(cairo_surface_t* surface);
/// A new ARGB32 Cairo image surface holding the image. Caller destroys it.
cairo_surface_t* surfaceFromImage(const RgbaImage& image);

/// Font size (pixels) and line height used for captions at this image width.
double captionFontSize(int width);
/// Height of the caption band for this caption (and an optional legend line), 0 if there is nothing to draw.
int captionBandHeight(const std::string& caption, bool hasLegend, int width);

/// One legend entry: a colour swatch (filled or a line) and its label.
struct LegendEntry {
  Rgb color;
  std::string label;
};
/// Selects the caption font (DejaVu Sans) on cr.
void selectCaptionFont(cairo_t* cr, bool bold);
/// Draws the caption lines (and the legend) in the band starting at y = top.
void drawCaption(cairo_t* cr, const std::string& caption, const std::vector<LegendEntry>& legend, double top, int width);

/// Cairo write callback (PNG and SVG streams): appends the bytes to the std::string* closure.
cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length);

/// Splits text at '\n'.
std::vector<std::string> splitLines(const std::string& text);

}  // namespace conformod::render_detail
