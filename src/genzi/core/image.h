#pragma once
// A plain interleaved image buffer, so headers across the project need not include OpenCV.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace genzi {

template <class T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<T> data;  // row-major, origin top-left, channels interleaved

  Image() = default;
  Image(int w, int h, int c, T fill = T{}) : width(w), height(h), channels(c), data(std::size_t(w) * h * c, fill) {}

  bool empty() const { return data.empty(); }
  T& at(int x, int y, int c = 0) { return data[(std::size_t(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const { return data[(std::size_t(y) * width + x) * channels + c]; }
};

using Image8 = Image<std::uint8_t>;
using ImageF = Image<float>;

// PNG / JPEG through OpenCV. Channels are RGB(A) order in memory (OpenCV's BGR is converted).
// Throws genzi::Error naming the file when it cannot be read or decoded.
Image8 read_image(const std::filesystem::path& path);
// Decodes an encoded PNG/JPEG held in memory (e.g. a texture embedded in a GLB); `what` names it in errors.
Image8 decode_image(const std::uint8_t* bytes, std::size_t size, const std::string& what);
// Writes atomically; the format follows the extension (.png, .jpg, .jpeg).
void write_image(const std::filesystem::path& path, const Image8& image);

}  // namespace genzi
