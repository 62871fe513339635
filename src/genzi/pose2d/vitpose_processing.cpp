#include "genzi/pose2d/vitpose_processing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "genzi/core/error.h"
#include "genzi/nn/json_config.h"

namespace genzi::pose2d {

VitPoseProcessingConfig read_vitpose_processing_config(const std::filesystem::path& folder) {
  VitPoseProcessingConfig config;
  const std::filesystem::path file = folder / "preprocessor_config.json";
  if (!std::filesystem::exists(file)) return config;
  const nn::JsonConfig json = nn::read_json_config(file);
  require(json.get<bool>("do_affine_transform", true), "genzi supports ViTPose's top-down crop only",
          {.file = file.string(), .field = "do_affine_transform", .value = "false", .expected = "true"});
  if (json.has("size")) {
    const nn::JsonConfig size(file, json.json().at("size"));
    config.width = size.require<int>("width");
    config.height = size.require<int>("height");
    require(config.width > 1 && config.height > 1, "the network input needs at least 2x2 pixels",
            {.file = file.string(), .field = "size", .value = json.json().at("size").dump()});
  }
  config.do_rescale = json.get<bool>("do_rescale", config.do_rescale);
  config.rescale_factor = json.get<double>("rescale_factor", config.rescale_factor);
  config.do_normalize = json.get<bool>("do_normalize", config.do_normalize);
  config.normalize_factor = json.get<double>("normalize_factor", config.normalize_factor);
  for (const auto& [field, target] : {std::pair{"image_mean", &config.image_mean}, std::pair{"image_std", &config.image_std}}) {
    if (!json.has(field)) continue;
    const auto values = json.require<std::vector<double>>(field);
    require(values.size() == 3, "expected one value per RGB channel",
            {.file = file.string(), .field = field, .value = json.json().at(field).dump(), .expected = "3 numbers"});
    std::copy(values.begin(), values.end(), target->begin());
  }
  for (double s : config.image_std) {
    require(s != 0.0, "image_std must not be 0", {.file = file.string(), .field = "image_std"});
  }
  return config;
}

CenterScale box_to_center_and_scale(const std::array<double, 4>& box_xywh, int width, int height,
                                    double normalize_factor, double padding_factor) {
  const double aspect_ratio = double(width) / double(height);
  double w = box_xywh[2], h = box_xywh[3];
  CenterScale result;
  result.center = {float(box_xywh[0] + w * 0.5), float(box_xywh[1] + h * 0.5)};
  if (w > aspect_ratio * h) {
    h = w * 1.0 / aspect_ratio;
  } else if (w < aspect_ratio * h) {
    w = h * aspect_ratio;
  }
  // float32 before the padding, as the processor's np.float32 array is multiplied by it.
  result.scale = {float(w / normalize_factor), float(h / normalize_factor)};
  result.scale[0] = float(double(result.scale[0]) * padding_factor);
  result.scale[1] = float(double(result.scale[1]) * padding_factor);
  return result;
}

std::array<float, 6> vitpose_warp_matrix(const CenterScale& box, int width, int height) {
  // get_warp_matrix(theta = 0, size_input = 2 * center, size_dst = size - 1, size_target = 200 * scale); the
  // products 2 * center and 200 * scale are float32, the rest float64 until stored.
  const float input_x = box.center[0] * 2.0f, input_y = box.center[1] * 2.0f;
  const float target_w = box.scale[0] * 200.0f, target_h = box.scale[1] * 200.0f;
  const double scale_x = (width - 1.0) / double(target_w);
  const double scale_y = (height - 1.0) / double(target_h);
  return {float(scale_x), -0.0f, float(scale_x * (-0.5 * double(input_x) + 0.5 * double(target_w))),
          0.0f, float(scale_y), float(scale_y * (-0.5 * double(input_y) + 0.5 * double(target_h)))};
}

namespace {

// The inverse of [[a, b, c], [d, e, f], [0, 0, 1]] in float64. The axis-aligned case takes LAPACK's steps for
// a triangular matrix (1/a, then -(c * (1/a))) so the sample positions match scipy.linalg.inv's to the bit.
std::array<double, 6> invert_affine(const std::array<float, 6>& m) {
  const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5];
  if (b == 0.0 && d == 0.0) {
    const double ia = 1.0 / a, ie = 1.0 / e;
    return {ia, 0.0, -(c * ia), 0.0, ie, -(f * ie)};
  }
  const double det = a * e - b * d;
  require(det != 0.0, "the crop warp matrix is singular");
  const double ia = e / det, ib = -b / det, id = -d / det, ie = a / det;
  return {ia, ib, -(ia * c + ib * f), id, ie, -(id * c + ie * f)};
}

}  // namespace

Image8 vitpose_warp(const Image8& image, const std::array<float, 6>& matrix, int width, int height) {
  require(image.channels >= 1 && image.channels <= 4 && !image.empty(), "expected a 1..4 channel image",
          {.field = "image", .value = std::to_string(image.channels) + " channels"});
  const std::array<double, 6> inv = invert_affine(matrix);
  Image8 out(width, height, image.channels, 0);
  const double max_x = image.width - 1.0, max_y = image.height - 1.0;
  for (int r = 0; r < height; ++r) {
    for (int col = 0; col < width; ++col) {
      // scipy works in (row, column) order: the swapped matrix gives row = f(r, col), column = g(r, col).
      double y = 0.0;
      y += inv[4] * r;
      y += inv[3] * col;
      y += inv[5];
      double x = 0.0;
      x += inv[1] * r;
      x += inv[0] * col;
      x += inv[2];
      // mode="constant": a sample outside the input's extent is cval; no blending towards it.
      if (!(y >= 0.0 && y <= max_y && x >= 0.0 && x <= max_x)) continue;
      const int y0 = int(std::floor(y)), x0 = int(std::floor(x));
      const double ty = y - y0, tx = x - x0;
      const int y1 = std::min(y0 + 1, image.height - 1), x1 = std::min(x0 + 1, image.width - 1);
      const double wy[2] = {1.0 - ty, ty}, wx[2] = {1.0 - tx, tx};
      const int ys[2] = {y0, y1}, xs[2] = {x0, x1};
      for (int ch = 0; ch < image.channels; ++ch) {
        double t = 0.0;
        for (int i = 0; i < 2; ++i) {
          for (int j = 0; j < 2; ++j) {
            double coeff = image.at(xs[j], ys[i], ch);
            coeff *= wy[i];
            coeff *= wx[j];
            t += coeff;
          }
        }
        // scipy's cast of an interpolated value to an unsigned output: round half up, clamp.
        t = t > 0.0 ? t + 0.5 : 0.0;
        out.at(col, r, ch) = std::uint8_t(std::min(t, 255.0));
      }
    }
  }
  return out;
}

std::vector<float> vitpose_pixel_values(const Image8& image, const std::array<double, 4>& box_xywh,
                                        const VitPoseProcessingConfig& config) {
  require(image.channels == 3, "ViTPose expects an RGB image",
          {.field = "image", .value = std::to_string(image.channels) + " channels", .expected = "3"});
  const CenterScale box =
      box_to_center_and_scale(box_xywh, config.width, config.height, config.normalize_factor, config.padding_factor);
  const Image8 crop = vitpose_warp(image, vitpose_warp_matrix(box, config.width, config.height), config.width,
                                   config.height);
  const std::size_t plane = std::size_t(config.width) * config.height;
  std::vector<float> values(3 * plane);
  for (int ch = 0; ch < 3; ++ch) {
    const float mean = float(config.image_mean[ch]), std_dev = float(config.image_std[ch]);
    for (std::size_t i = 0; i < plane; ++i) {
      const std::uint8_t v = crop.data[i * 3 + ch];
      float x = config.do_rescale ? float(double(v) * config.rescale_factor) : float(v);
      if (config.do_normalize) x = (x - mean) / std_dev;
      values[ch * plane + i] = x;
    }
  }
  return values;
}

namespace {

// numpy's pairwise sum for a short float64 vector (its 8-way unrolled block, then the rest in order).
double numpy_sum(const std::vector<double>& a) {
  if (a.size() < 8) {
    double res = 0.0;
    for (double v : a) res += v;
    return res;
  }
  double r[8];
  for (int i = 0; i < 8; ++i) r[i] = a[i];
  std::size_t i = 8;
  for (; i + 8 <= a.size(); i += 8) {
    for (int j = 0; j < 8; ++j) r[j] += a[i + j];
  }
  double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
  for (; i < a.size(); ++i) res += a[i];
  return res;
}

// scipy.ndimage's Gaussian kernel: exp(-0.5 / sigma^2 * x^2) for x = -radius..radius, normalised to sum 1.
std::vector<double> gaussian_kernel(double sigma, int radius) {
  std::vector<double> phi;
  const double sigma2 = sigma * sigma;
  for (int x = -radius; x <= radius; ++x) phi.push_back(std::exp(-0.5 / sigma2 * double(x * x)));
  const double sum = numpy_sum(phi);
  for (double& v : phi) v = v / sum;
  return phi;
}

// mode="reflect" (d c b a | a b c d | d c b a) for any offset.
int reflect_index(int i, int n) {
  const int period = 2 * n;
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - 1 - i;
}

// One gaussian_filter1d pass over a float32 plane along x (step 1) or y (step width), written back as float32.
void correlate_symmetric(std::vector<float>& plane, int height, int width, bool along_y, const std::vector<double>& kernel) {
  const int radius = int(kernel.size() / 2);
  const int lines = along_y ? width : height, length = along_y ? height : width;
  std::vector<double> line(length);
  for (int l = 0; l < lines; ++l) {
    auto at = [&](int i) -> float& { return along_y ? plane[std::size_t(i) * width + l] : plane[std::size_t(l) * width + i]; };
    for (int i = 0; i < length; ++i) line[i] = at(i);
    for (int i = 0; i < length; ++i) {
      double t = line[i] * kernel[radius];
      for (int j = radius; j >= 1; --j) {
        t += (line[reflect_index(i - j, length)] + line[reflect_index(i + j, length)]) * kernel[radius - j];
      }
      at(i) = float(t);
    }
  }
}

}  // namespace

std::vector<lift::Keypoint2d> vitpose_decode_heatmaps(const std::vector<float>& heatmaps, int num_keypoints, int height,
                                                      int width, const CenterScale& box, int kernel_size) {
  const std::size_t plane = std::size_t(height) * width;
  require(num_keypoints > 0 && height > 1 && width > 1 && heatmaps.size() == plane * num_keypoints,
          "heatmaps do not have the stated shape",
          {.field = "heatmaps", .value = std::to_string(heatmaps.size()) + " values",
           .expected = std::to_string(num_keypoints) + " x " + std::to_string(height) + " x " + std::to_string(width)});
  require(kernel_size >= 1, "the DARK kernel size must be positive", {.field = "kernel_size", .value = std::to_string(kernel_size)});

  // get_keypoint_predictions: first maximum, (-1, -1) unless it is positive.
  std::vector<std::array<float, 2>> coords(num_keypoints);
  std::vector<float> scores(num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) {
    const float* map = heatmaps.data() + k * plane;
    const std::size_t best = std::size_t(std::max_element(map, map + plane) - map);
    scores[k] = map[best];
    coords[k] = scores[k] > 0.0f ? std::array<float, 2>{float(best % width), float(best / width)}
                                 : std::array<float, 2>{-1.0f, -1.0f};
  }

  // post_dark_unbiased_data_processing: blur (sigma 0.8), clip to [0.001, 50], log, edge-pad by one, all
  // channels laid end to end as the processor flattens them; its index arithmetic reads that flat array, and
  // a (-1, -1) peak reaches into the neighbouring channel (Python wraps a negative index to the end).
  const std::vector<double> kernel = gaussian_kernel(0.8, (kernel_size - 1) / 2);
  const int pw = width + 2, ph = height + 2;
  std::vector<float> padded(std::size_t(pw) * ph * num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) {
    std::vector<float> map(heatmaps.begin() + k * plane, heatmaps.begin() + (k + 1) * plane);
    correlate_symmetric(map, height, width, true, kernel);
    correlate_symmetric(map, height, width, false, kernel);
    for (float& v : map) v = std::log(std::clamp(v, 0.001f, 50.0f));
    float* out = padded.data() + std::size_t(k) * pw * ph;
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        out[std::size_t(y) * pw + x] = map[std::size_t(std::clamp(y - 1, 0, height - 1)) * width + std::clamp(x - 1, 0, width - 1)];
      }
    }
  }
  const auto total = std::int64_t(padded.size());
  auto flat = [&](std::int64_t i) { return padded[std::size_t(i < 0 ? i + total : i)]; };

  const float full_w = box.scale[0] * 200.0f, full_h = box.scale[1] * 200.0f;
  const auto step_x = float(double(full_w) / (width - 1.0)), step_y = float(double(full_h) / (height - 1.0));
  std::vector<lift::Keypoint2d> keypoints(num_keypoints);
  for (int k = 0; k < num_keypoints; ++k) {
    const std::int64_t index = std::int64_t(coords[k][0] + 1 + (coords[k][1] + 1) * float(pw)) + std::int64_t(pw) * ph * k;
    const float i_ = flat(index), ix1 = flat(index + 1), iy1 = flat(index + pw), ix1y1 = flat(index + pw + 1);
    const float ix1_y1_ = flat(index - pw - 1), ix1_ = flat(index - 1), iy1_ = flat(index - pw);
    const float dx = 0.5f * (ix1 - ix1_), dy = 0.5f * (iy1 - iy1_);
    const float dxx = ix1 - 2.0f * i_ + ix1_, dyy = iy1 - 2.0f * i_ + iy1_;
    const float dxy = 0.5f * (ix1y1 - ix1 - iy1 + i_ + i_ - ix1_ - iy1_ + ix1_y1_);
    // Newton step with the Hessian regularised by float32 epsilon on the diagonal, as the processor does.
    const double eps = std::numeric_limits<float>::epsilon();
    const double a = double(dxx) + eps, b = dxy, d = double(dyy) + eps;
    const double det = a * d - b * b;
    const double step_dx = (d * dx - b * dy) / det, step_dy = (-b * dx + a * dy) / det;
    const auto x = float(double(coords[k][0]) - step_dx), y = float(double(coords[k][1]) - step_dy);
    // transform_preds: heatmap pixel -> image pixel, (size - 1) spacing ("unbiased").
    keypoints[k].x = x * step_x + box.center[0] - full_w * 0.5f;
    keypoints[k].y = y * step_y + box.center[1] - full_h * 0.5f;
    keypoints[k].score = scores[k];
  }
  return keypoints;
}

}  // namespace genzi::pose2d
