// PNG / JPEG via OpenCV, converted between OpenCV's BGR(A) and genzi's RGB(A) at this boundary only.
#include "genzi/core/image.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/mapped_file.h"

namespace genzi {
namespace {

Image8 to_image(const cv::Mat& decoded, const std::string& what) {
  cv::Mat mat = decoded;
  if (mat.depth() == CV_16U) {
    mat.convertTo(mat, CV_8U, 1.0 / 257.0);  // 65535 -> 255
  } else if (mat.depth() != CV_8U) {
    throw Error("unsupported image sample type", {.file = what, .field = "depth", .value = std::to_string(mat.depth()),
                                                  .expected = "8- or 16-bit samples"});
  }
  const int channels = mat.channels();
  if (channels == 3) cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  if (channels == 4) cv::cvtColor(mat, mat, cv::COLOR_BGRA2RGBA);
  if (!mat.isContinuous()) mat = mat.clone();
  Image8 image(mat.cols, mat.rows, channels);
  std::memcpy(image.data.data(), mat.data, image.data.size());
  return image;
}

}  // namespace

Image8 decode_image(const std::uint8_t* bytes, std::size_t size, const std::string& what) {
  if (bytes == nullptr || size == 0) throw Error("image data is empty", {.file = what, .expected = "PNG or JPEG bytes"});
  if (size > INT32_MAX) throw Error("image data is too large", {.file = what, .value = std::to_string(size) + " bytes", .expected = "under 2 GiB"});
  cv::Mat decoded;
  try {
    // imdecode does not write through the Mat header; the const_cast only satisfies its signature.
    const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(bytes));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error("cannot decode image", {.file = what, .value = e.what(), .expected = "a PNG or JPEG image"});
  }
  if (decoded.empty()) throw Error("cannot decode image", {.file = what, .expected = "a PNG or JPEG image"});
  return to_image(decoded, what);
}

Image8 read_image(const std::filesystem::path& path) {
  const MappedFile file(path);
  return decode_image(file.bytes().data(), file.bytes().size(), path.string());
}

void write_image(const std::filesystem::path& path, const Image8& image) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  if (!jpeg && ext != ".png") throw Error("unsupported image format", {.file = path.string(), .field = "extension", .value = ext, .expected = ".png, .jpg or .jpeg"});
  const int c = image.channels;
  if (!(c == 1 || c == 3 || (c == 4 && !jpeg))) {
    throw Error("unsupported channel count", {.file = path.string(), .field = "channels", .value = std::to_string(c),
                                              .expected = jpeg ? "1 or 3 for JPEG" : "1, 3 or 4"});
  }
  if (image.width <= 0 || image.height <= 0 || image.data.size() != std::size_t(image.width) * image.height * c) {
    throw Error("image buffer does not match its size", {.file = path.string(), .field = "data",
                                                         .value = std::to_string(image.data.size()) + " bytes for " +
                                                                  std::to_string(image.width) + "x" + std::to_string(image.height) +
                                                                  "x" + std::to_string(c)});
  }
  const cv::Mat rgb(image.height, image.width, CV_8UC(c), const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  if (c == 3) cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  else if (c == 4) cv::cvtColor(rgb, bgr, cv::COLOR_RGBA2BGRA);
  else bgr = rgb;
  write_atomically(path, [&](const std::filesystem::path& temp) {
    bool ok = false;
    try {
      ok = cv::imwrite(temp.string(), bgr);
    } catch (const cv::Exception& e) {
      throw Error("cannot encode image", {.file = path.string(), .value = e.what()});
    }
    if (!ok) throw Error("could not write image", {.file = path.string()});
  });
}

}  // namespace genzi
