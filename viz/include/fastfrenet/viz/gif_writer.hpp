#pragma once
/// \file
/// Animated GIF output (giflib): frames are written as they come, each mapped to a fixed 6x7x6 colour cube (no
/// per-frame quantisation, so the palette is one global table and consecutive frames cost no extra colour maps).

#include <string>

#include "fastfrenet/viz/scene.hpp"

struct GifFileType;

namespace fastfrenet::viz {

class GifWriter {
 public:
  /// Opens `path` for frames of width x height, each shown `delay_cs` hundredths of a second, looping forever.
  /// Throws InvalidInput naming the path when it cannot be created or the size is not positive.
  GifWriter(const std::string& path, int width, int height, int delay_cs = 10);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  /// Appends a frame (its size must be the writer's).
  void add(const Image& image);
  /// Finishes the file (also done by the destructor, which cannot report errors).
  void close();
  int frames() const noexcept { return frames_; }

 private:
  GifFileType* gif_ = nullptr;
  std::string path_;
  int width_, height_, delay_cs_, frames_ = 0;
};

}  // namespace fastfrenet::viz
