#include "fastfrenet/viz/gif_writer.hpp"

#include <fcntl.h>
#include <gif_lib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::viz {
namespace {

// The 6 x 7 x 6 colour cube (252 entries): green gets the extra level, the eye resolves it best.
constexpr int kR = 6, kG = 7, kB = 6;

int level(std::uint32_t channel, int levels) { return static_cast<int>((channel * (levels - 1) + 127) / 255); }

}  // namespace

GifWriter::GifWriter(const std::string& path, int width, int height, int delay_cs)
    : path_(path), width_(width), height_(height), delay_cs_(delay_cs) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535 || delay_cs < 0)
    throw InvalidInput("gif: bad size or delay for " + path);
  int error = 0;
  // open() ourselves: giflib's EGifOpenFileName creates the file with mode 0600; this one gets 0666 less the umask,
  // as every other output file. giflib owns (and closes) the descriptor from here on.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
  if (fd < 0) throw InvalidInput("gif: cannot create " + path + " (" + std::strerror(errno) + ")");
  gif_ = EGifOpenFileHandle(fd, &error);
  if (!gif_) {
    ::close(fd);
    throw InvalidInput("gif: cannot create " + path + " (" + GifErrorString(error) + ")");
  }
  EGifSetGifVersion(gif_, true);
  std::vector<GifColorType> colours(256, GifColorType{0, 0, 0});
  for (int r = 0; r < kR; ++r)
    for (int g = 0; g < kG; ++g)
      for (int b = 0; b < kB; ++b)
        colours[(r * kG + g) * kB + b] = {static_cast<GifByteType>(r * 255 / (kR - 1)),
                                          static_cast<GifByteType>(g * 255 / (kG - 1)),
                                          static_cast<GifByteType>(b * 255 / (kB - 1))};
  ColorMapObject* map = GifMakeMapObject(256, colours.data());
  const bool ok = map && EGifPutScreenDesc(gif_, width, height, 8, 0, map) == GIF_OK;
  GifFreeMapObject(map);
  // NETSCAPE2.0 application extension: loop forever.
  static const GifByteType app[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  static const GifByteType loop[] = {1, 0, 0};
  if (!ok || EGifPutExtensionLeader(gif_, APPLICATION_EXT_FUNC_CODE) != GIF_OK ||
      EGifPutExtensionBlock(gif_, sizeof app, app) != GIF_OK || EGifPutExtensionBlock(gif_, sizeof loop, loop) != GIF_OK ||
      EGifPutExtensionTrailer(gif_) != GIF_OK) {
    EGifCloseFile(gif_, &error);
    gif_ = nullptr;
    throw InvalidInput("gif: cannot write the header of " + path);
  }
}

GifWriter::~GifWriter() {
  try {
    close();
  } catch (...) {  // a destructor cannot report; call close() to see errors
  }
}

void GifWriter::add(const Image& image) {
  if (!gif_) throw InvalidInput("gif: " + path_ + " is closed");
  if (image.width != width_ || image.height != height_)
    throw InvalidInput("gif: frame of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                       " for a " + std::to_string(width_) + "x" + std::to_string(height_) + " animation");
  GraphicsControlBlock gcb{};
  gcb.DisposalMode = DISPOSE_DO_NOT;
  gcb.DelayTime = delay_cs_;
  gcb.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType ext[4];
  const size_t n = EGifGCBToExtension(&gcb, ext);
  if (EGifPutExtension(gif_, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(n), ext) != GIF_OK ||
      EGifPutImageDesc(gif_, 0, 0, width_, height_, false, nullptr) != GIF_OK)
    throw InvalidInput("gif: cannot write a frame of " + path_);
  std::vector<GifPixelType> line(static_cast<std::size_t>(width_));
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::uint32_t p = image.pixels[static_cast<std::size_t>(y) * width_ + x];  // opaque ARGB
      line[x] = static_cast<GifPixelType>((level((p >> 16) & 0xff, kR) * kG + level((p >> 8) & 0xff, kG)) * kB +
                                          level(p & 0xff, kB));
    }
    if (EGifPutLine(gif_, line.data(), width_) != GIF_OK) throw InvalidInput("gif: cannot write a frame of " + path_);
  }
  ++frames_;
}

void GifWriter::close() {
  if (!gif_) return;
  int error = 0;
  const int rc = EGifCloseFile(gif_, &error);
  gif_ = nullptr;
  if (rc != GIF_OK) throw InvalidInput("gif: cannot finish " + path_ + " (" + GifErrorString(error) + ")");
}

}  // namespace fastfrenet::viz
