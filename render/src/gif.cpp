// Animated GIF output through giflib: one frame per step, each rasterised by
// png.cpp and reduced to 256 colours. The only translation unit that sees
// giflib.
#include <gif_lib.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#include "pshield/models/error.hpp"
#include "pshield/render/render.hpp"

namespace pshield::render {

namespace {

[[noreturn]] void fail(const std::string& what, int code) {
  throw Error(errc::render_gif, {}, what + ": " + (GifErrorString(code) != nullptr ? GifErrorString(code) : "?"));
}

int append(GifFileType* gif, const GifByteType* data, int length) {
  static_cast<std::string*>(gif->UserData)
      ->append(reinterpret_cast<const char*>(data), static_cast<std::size_t>(length));
  return length;
}

struct Closer {
  void operator()(GifFileType* gif) const {
    int error = 0;
    (void)EGifCloseFile(gif, &error);
  }
};
struct MapFree {
  void operator()(ColorMapObject* m) const { GifFreeMapObject(m); }
};

}  // namespace

std::vector<std::size_t> animation_steps(std::size_t steps, std::size_t max_frames) {
  std::vector<std::size_t> out;
  if (steps == 0 || max_frames == 0) return out;
  if (max_frames == 1) return {steps - 1};  // the end is what a single frame should show
  if (steps <= max_frames) {
    for (std::size_t t = 0; t < steps; ++t) out.push_back(t);
    return out;
  }
  // max_frames evenly spaced steps from 0 to steps - 1.
  for (std::size_t k = 0; k < max_frames; ++k) out.push_back(k * (steps - 1) / (max_frames - 1));
  return out;
}

std::string render_gif(const RenderInput& input, const SvgOptions& options, const GifOptions& gif) {
  const std::vector<std::size_t> steps = animation_steps(step_count(input), gif.max_frames);
  SvgOptions frame = options;
  frame.step = 0;
  const PixelSize size = picture_size(input, frame);
  std::string bytes;
  int error = 0;
  std::unique_ptr<GifFileType, Closer> out(EGifOpen(&bytes, append, &error));
  if (!out) fail("giflib cannot start the GIF", error);
  EGifSetGifVersion(out.get(), true);
  if (EGifPutScreenDesc(out.get(), static_cast<int>(size.width), static_cast<int>(size.height), 8, 0, nullptr) ==
      GIF_ERROR) {
    fail("giflib cannot write the screen descriptor", out->Error);
  }
  // Loop for ever (the NETSCAPE2.0 application extension).
  const std::array<GifByteType, 3> loop{1, 0, 0};
  if (EGifPutExtensionLeader(out.get(), APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(out.get(), 11, "NETSCAPE2.0") == GIF_ERROR ||
      EGifPutExtensionBlock(out.get(), 3, loop.data()) == GIF_ERROR ||
      EGifPutExtensionTrailer(out.get()) == GIF_ERROR) {
    fail("giflib cannot write the loop extension", out->Error);
  }
  const int delay = std::max(1, 100 / std::clamp(gif.fps, 1, 50));  // hundredths of a second
  const auto w = static_cast<std::size_t>(size.width);
  const auto h = static_cast<std::size_t>(size.height);
  std::vector<GifByteType> indices(w * h);
  std::array<GifColorType, 256> palette{};
  for (std::size_t k = 0; k < steps.size(); ++k) {
    frame.step = steps[k];
    Rgb rgb = rasterise_rgb(render_svg(input, frame), size);
    int colours = 256;
    if (GifQuantizeBuffer(static_cast<unsigned>(w), static_cast<unsigned>(h), &colours, rgb.r.data(), rgb.g.data(),
                          rgb.b.data(), indices.data(), palette.data()) == GIF_ERROR) {
      fail("giflib cannot reduce frame " + std::to_string(k) + " to 256 colours", E_GIF_ERR_NOT_ENOUGH_MEM);
    }
    const std::unique_ptr<ColorMapObject, MapFree> map(GifMakeMapObject(256, palette.data()));
    if (!map) fail("giflib cannot make a colour map", E_GIF_ERR_NOT_ENOUGH_MEM);
    GraphicsControlBlock gcb{};
    gcb.DisposalMode = DISPOSE_DO_NOT;
    gcb.UserInputFlag = false;
    // The last frame stays a little longer, so that the end can be read.
    gcb.DelayTime = k + 1 == steps.size() ? std::max(delay, 150) : delay;
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    std::array<GifByteType, 4> ext{};
    (void)EGifGCBToExtension(&gcb, ext.data());
    if (EGifPutExtension(out.get(), GRAPHICS_EXT_FUNC_CODE, 4, ext.data()) == GIF_ERROR ||
        EGifPutImageDesc(out.get(), 0, 0, static_cast<int>(w), static_cast<int>(h), false, map.get()) == GIF_ERROR) {
      fail("giflib cannot start frame " + std::to_string(k), out->Error);
    }
    for (std::size_t y = 0; y < h; ++y) {
      if (EGifPutLine(out.get(), indices.data() + y * w, static_cast<int>(w)) == GIF_ERROR) {
        fail("giflib cannot write frame " + std::to_string(k), out->Error);
      }
    }
  }
  error = 0;
  if (EGifCloseFile(out.release(), &error) == GIF_ERROR) fail("giflib cannot finish the GIF", error);
  return bytes;
}

}  // namespace pshield::render
