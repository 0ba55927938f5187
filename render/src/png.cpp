// PNG output, and the frames of a GIF: the SVG rasterised by librsvg onto a
// cairo image surface. The only translation unit that sees librsvg, cairo
// and GLib.
#include <cairo.h>
#include <librsvg/rsvg.h>

#include <cstdint>
#include <memory>

#include "pshield/models/error.hpp"
#include "pshield/render/render.hpp"

namespace pshield::render {

namespace {

struct GObjectUnref {
  void operator()(RsvgHandle* h) const { g_object_unref(h); }
};
struct SurfaceDestroy {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct CairoDestroy {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

// cairo's largest image surface side.
constexpr std::int64_t kMaxSide = 32767;

[[noreturn]] void fail(const std::string& message) {
  throw Error(errc::render_png, {}, message);
}

[[noreturn]] void fail(GError* error, const char* what) {
  std::string message = std::string(what) + ": " + (error != nullptr ? error->message : "unknown error");
  if (error != nullptr) g_error_free(error);
  fail(message);
}

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

namespace {

// The SVG drawn by librsvg onto a cairo image surface of `size` pixels,
// over white when `white` (else transparent).
std::unique_ptr<cairo_surface_t, SurfaceDestroy> draw(std::string_view svg, PixelSize size, bool white) {
  if (size.width < 1 || size.height < 1 || size.width > kMaxSide || size.height > kMaxSide) {
    fail("a picture of " + std::to_string(size.width) + "x" + std::to_string(size.height) +
         " pixels is beyond cairo's limit of " + std::to_string(kMaxSide) + " per side; choose fewer pixels per cell");
  }
  GError* error = nullptr;
  const std::unique_ptr<RsvgHandle, GObjectUnref> handle(
      rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &error));
  if (!handle) fail(error, "librsvg cannot read the SVG");
  std::unique_ptr<cairo_surface_t, SurfaceDestroy> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(size.width), static_cast<int>(size.height)));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    fail(std::string("cairo cannot make the image: ") + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  {
    const std::unique_ptr<cairo_t, CairoDestroy> cr(cairo_create(surface.get()));
    if (white) {
      cairo_set_source_rgb(cr.get(), 1, 1, 1);
      cairo_paint(cr.get());
    }
    const RsvgRectangle viewport{0, 0, static_cast<double>(size.width), static_cast<double>(size.height)};
    if (rsvg_handle_render_document(handle.get(), cr.get(), &viewport, &error) == FALSE) {
      fail(error, "librsvg cannot draw the SVG");
    }
  }
  cairo_surface_flush(surface.get());
  return surface;
}

}  // namespace

std::string rasterise_png(std::string_view svg, PixelSize size) {
  const auto surface = draw(svg, size, false);
  std::string png;
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface.get(), append, &png);
  if (status != CAIRO_STATUS_SUCCESS)
    fail(std::string("cairo cannot write the PNG: ") + cairo_status_to_string(status));
  return png;
}

Rgb rasterise_rgb(std::string_view svg, PixelSize size) {
  const auto surface = draw(svg, size, true);
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const auto stride = static_cast<std::size_t>(cairo_image_surface_get_stride(surface.get()));
  const auto w = static_cast<std::size_t>(size.width);
  const auto h = static_cast<std::size_t>(size.height);
  Rgb out{size, std::vector<std::uint8_t>(w * h), std::vector<std::uint8_t>(w * h), std::vector<std::uint8_t>(w * h)};
  for (std::size_t y = 0; y < h; ++y) {
    // Opaque over white, so no alpha to undo; ARGB32 is one native-endian
    // 32-bit word per pixel.
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
    for (std::size_t x = 0; x < w; ++x) {
      const std::uint32_t p = row[x];
      out.r[y * w + x] = static_cast<std::uint8_t>(p >> 16);
      out.g[y * w + x] = static_cast<std::uint8_t>(p >> 8);
      out.b[y * w + x] = static_cast<std::uint8_t>(p);
    }
  }
  return out;
}

}  // namespace pshield::render
