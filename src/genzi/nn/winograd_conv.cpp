#include "genzi/nn/winograd_conv.h"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <c10/core/GradMode.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

namespace genzi::nn {
namespace {

constexpr std::int64_t kTile = 4;     // output tile side
constexpr std::int64_t kPatch = 6;    // input patch side: tile + kernel - 1
constexpr std::int64_t kPoints = 36;  // kPatch², one GEMM each
// The transformed inputs and the products of one chunk of tile rows: small enough to stay in the last-level cache
// between the transforms and the GEMMs, large enough for the GEMMs to run at full speed.
constexpr std::int64_t kChunkBytes = std::int64_t(24) << 20;
constexpr std::int64_t kMinChunkTiles = 128;

// The interpolation points 0, ±1, ±2 and ∞ (Lavin and Gray's F(4×4, 3×3)): the filter transform G (6×3).
constexpr float kG[6][3] = {{1.0f / 4, 0, 0},
                            {-1.0f / 6, -1.0f / 6, -1.0f / 6},
                            {-1.0f / 6, 1.0f / 6, -1.0f / 6},
                            {1.0f / 24, 1.0f / 12, 1.0f / 6},
                            {1.0f / 24, -1.0f / 12, 1.0f / 6},
                            {0, 0, 1}};

// The transforms are plain loops and the build targets baseline x86-64 (SSE2): GCC compiles each twice and the
// loader picks the AVX2 + FMA version where the CPU has it.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GENZI_AVX2_CLONES __attribute__((target_clones("arch=haswell", "default")))
#else
#define GENZI_AVX2_CLONES
#endif

struct Geometry {
  std::int64_t batch, channels, outputs, height, width;
  std::int64_t tiles_y, tiles_x;
  std::int64_t tile_rows() const { return batch * tiles_y; }
};

// G g Gᵀ for `lanes` consecutive filters of one output channel, the lanes innermost so that the compiler
// vectorises across filters. `taps` holds the filters' nine taps each; `u` gets point p of lane l at u[p·stride + l].
template <int kLanes>
[[gnu::always_inline]] inline void transform_filter_lanes(const float* taps, int lanes, float* u, std::int64_t stride) {
  float t[9][kLanes], gg[6][3][kLanes];
  for (int l = 0; l < lanes; ++l)
    for (int k = 0; k < 9; ++k) t[k][l] = taps[l * 9 + k];
  for (int i = 0; i < 6; ++i)
    for (int b = 0; b < 3; ++b)
      for (int l = 0; l < kLanes; ++l) gg[i][b][l] = kG[i][0] * t[b][l] + kG[i][1] * t[3 + b][l] + kG[i][2] * t[6 + b][l];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      float* out = u + (6 * i + j) * stride;
      for (int l = 0; l < lanes; ++l) out[l] = kG[j][0] * gg[i][0][l] + kG[j][1] * gg[i][1][l] + kG[j][2] * gg[i][2][l];
    }
}

// Points of the filters weight[o][·] for o in [first, last).
GENZI_AVX2_CLONES void transform_filter_rows(const float* w, std::int64_t channels, std::int64_t first,
                                             std::int64_t last, float* out, std::int64_t stride) {
  constexpr int kLanes = 8;
  for (std::int64_t o = first; o < last; ++o) {
    std::int64_t c = 0;
    for (; c + kLanes <= channels; c += kLanes)
      transform_filter_lanes<kLanes>(w + (o * channels + c) * 9, kLanes, out + o * channels + c, stride);
    for (; c < channels; ++c) transform_filter_lanes<1>(w + (o * channels + c) * 9, 1, out + o * channels + c, stride);
  }
}

// U[p][o][c] = (G g Gᵀ)_p for the filter g = weight[o][c].
at::Tensor transform_filters(const at::Tensor& weight) {
  const std::int64_t outputs = weight.size(0), channels = weight.size(1);
  at::Tensor u = at::empty({kPoints, outputs, channels}, weight.options());
  const float* w = weight.data_ptr<float>();
  float* out = u.data_ptr<float>();
  at::parallel_for(0, outputs, 1, [&](std::int64_t first, std::int64_t last) {
    transform_filter_rows(w, channels, first, last, out, outputs * channels);
  });
  return u;
}

// Bᵀ·d for six values of a patch column or row. Inlined into the loops below, which run it across tiles or pixels
// so that the compiler vectorises it.
[[gnu::always_inline]] inline std::array<float, 6> input_points(float d0, float d1, float d2, float d3, float d4,
                                                                 float d5) {
  return {4 * d0 - 5 * d2 + d4,           -4 * (d1 + d2) + d3 + d4,      4 * (d1 - d2) - d3 + d4,
          2 * (d3 - d1) - d2 + d4,        2 * (d1 - d3) - d2 + d4,       4 * d1 - 5 * d3 + d5};
}

// Aᵀ·m for six points of a tile column or row: four outputs.
[[gnu::always_inline]] inline std::array<float, 4> output_points(float m0, float m1, float m2, float m3, float m4,
                                                                  float m5) {
  const float a = m1 + m2, s = m1 - m2, c = m3 + m4, e = m3 - m4;
  return {m0 + a + c, s + 2 * e, a + 4 * c, s + 8 * e + m5};
}

// The jobs [first, last) of transform_inputs: job = channel · rows + tile row within the chunk.
GENZI_AVX2_CLONES void transform_input_jobs(const float* x, const Geometry& g, std::int64_t first_row,
                                            std::int64_t rows, float* v, std::int64_t v_stride, std::int64_t first,
                                            std::int64_t last) {
  const std::int64_t padded = kTile * g.tiles_x + 2;  // one zero column left, the rest right
  std::vector<float> patch_rows(std::size_t(kPatch * padded)), columns(std::size_t(kPatch * padded));
  for (std::int64_t job = first; job < last; ++job) {
    const std::int64_t c = job / rows, row = first_row + job % rows;
    const std::int64_t n = row / g.tiles_y, y0 = (row % g.tiles_y) * kTile - 1;
    const float* plane = x + (n * g.channels + c) * g.height * g.width;
    std::fill(patch_rows.begin(), patch_rows.end(), 0.0f);
    for (std::int64_t r = 0; r < kPatch; ++r)
      if (y0 + r >= 0 && y0 + r < g.height)
        std::memcpy(patch_rows.data() + r * padded + 1, plane + (y0 + r) * g.width, sizeof(float) * g.width);
    // Bᵀ down the six patch rows, along the whole padded row.
    const float* d = patch_rows.data();
    for (std::int64_t x = 0; x < padded; ++x) {
      const std::array<float, 6> r = input_points(d[x], d[padded + x], d[2 * padded + x], d[3 * padded + x],
                                                  d[4 * padded + x], d[5 * padded + x]);
      for (int i = 0; i < kPatch; ++i) columns[std::size_t(i * padded + x)] = r[std::size_t(i)];
    }
    float* out = v + c * v_stride + (job % rows) * g.tiles_x;
    for (int i = 0; i < kPatch; ++i) {
      const float* row = columns.data() + i * padded;
      float* o0 = out + (6 * i) * g.channels * v_stride;
      const std::int64_t step = g.channels * v_stride;
      for (std::int64_t tx = 0; tx < g.tiles_x; ++tx) {
        const float* e = row + kTile * tx;
        const std::array<float, 6> r = input_points(e[0], e[1], e[2], e[3], e[4], e[5]);
        for (int j = 0; j < kPatch; ++j) o0[j * step + tx] = r[std::size_t(j)];
      }
    }
  }
}

// V[p][c][t] = (Bᵀ d B)_p for the 6×6 input patch d of tile t and channel c (zero outside the image), for the
// tile rows [first_row, first_row + rows); t counts from the chunk's first tile.
void transform_inputs(const float* x, const Geometry& g, std::int64_t first_row, std::int64_t rows, float* v,
                      std::int64_t v_stride) {
  at::parallel_for(0, g.channels * rows, 1, [&](std::int64_t first, std::int64_t last) {
    transform_input_jobs(x, g, first_row, rows, v, v_stride, first, last);
  });
}

// The jobs [first, last) of transform_outputs: job = output channel · rows + tile row within the chunk.
GENZI_AVX2_CLONES void transform_output_jobs(const float* m, std::int64_t m_stride, const float* bias,
                                             const Geometry& g, std::int64_t first_row, std::int64_t rows, float* y,
                                             std::int64_t first, std::int64_t last) {
  const std::int64_t tiles_x = g.tiles_x, width = kTile * tiles_x;
  std::vector<float> down(std::size_t(kTile * kPatch * tiles_x)), out_rows(std::size_t(kTile * width));
  for (std::int64_t job = first; job < last; ++job) {
    const std::int64_t o = job / rows, row = first_row + job % rows;
    const std::int64_t n = row / g.tiles_y, y0 = (row % g.tiles_y) * kTile;
    const float b = bias ? bias[o] : 0.0f;
    const float* base = m + o * m_stride + (job % rows) * tiles_x;
    const std::int64_t step = g.outputs * m_stride;  // from point p to p + 1
    // Aᵀ down the point rows: down[i][j][tx] = Σ_r Aᵀ[i][r] M[6r + j].
    for (int j = 0; j < kPatch; ++j) {
      const float *m0 = base + j * step, *m1 = m0 + 6 * step, *m2 = m1 + 6 * step, *m3 = m2 + 6 * step,
                  *m4 = m3 + 6 * step, *m5 = m4 + 6 * step;
      float* d0 = down.data() + j * tiles_x;
      float *d1 = d0 + kPatch * tiles_x, *d2 = d1 + kPatch * tiles_x, *d3 = d2 + kPatch * tiles_x;
      for (std::int64_t tx = 0; tx < tiles_x; ++tx) {
        const std::array<float, 4> o = output_points(m0[tx], m1[tx], m2[tx], m3[tx], m4[tx], m5[tx]);
        d0[tx] = o[0];
        d1[tx] = o[1];
        d2[tx] = o[2];
        d3[tx] = o[3];
      }
    }
    // Aᵀ along the point columns, into four output rows.
    for (int i = 0; i < kTile; ++i) {
      const float* d = down.data() + i * kPatch * tiles_x;
      float* r = out_rows.data() + i * width;
      for (std::int64_t tx = 0; tx < tiles_x; ++tx) {
        const std::array<float, 4> o = output_points(d[tx], d[tiles_x + tx], d[2 * tiles_x + tx], d[3 * tiles_x + tx],
                                                     d[4 * tiles_x + tx], d[5 * tiles_x + tx]);
        for (int q = 0; q < kTile; ++q) r[kTile * tx + q] = o[std::size_t(q)] + b;
      }
    }
    const std::int64_t valid_rows = std::min(kTile, g.height - y0);
    float* plane = y + (n * g.outputs + o) * g.height * g.width;
    for (std::int64_t i = 0; i < valid_rows; ++i)
      std::memcpy(plane + (y0 + i) * g.width, out_rows.data() + i * width, sizeof(float) * g.width);
  }
}

// y's rows from the products M[p][o][t]: Aᵀ M A plus the bias for every tile, cropped at the image's edge.
void transform_outputs(const float* m, std::int64_t m_stride, const float* bias, const Geometry& g,
                       std::int64_t first_row, std::int64_t rows, float* y) {
  at::parallel_for(0, g.outputs * rows, 1, [&](std::int64_t first, std::int64_t last) {
    transform_output_jobs(m, m_stride, bias, g, first_row, rows, y, first, last);
  });
}

}  // namespace

bool winograd_applies(const at::Tensor& x, const at::Tensor& weight, std::int64_t stride, std::int64_t padding,
                      const WinogradThresholds& at_least) {
  const bool wants_grad = at::GradMode::is_enabled() && (x.requires_grad() || weight.requires_grad());
  return !wants_grad && x.device().is_cpu() && x.layout() == at::kStrided && x.scalar_type() == at::kFloat &&
         weight.scalar_type() == at::kFloat && x.dim() == 4 && weight.dim() == 4 && weight.size(2) == 3 &&
         weight.size(3) == 3 && weight.size(1) == x.size(1) && stride == 1 && padding == 1 &&
         x.size(2) >= at_least.min_side && x.size(3) >= at_least.min_side && x.size(1) >= at_least.min_channels &&
         weight.size(0) >= at_least.min_channels;
}

at::Tensor winograd_conv3x3(const at::Tensor& x_in, const at::Tensor& weight, const at::Tensor& bias_in) {
  RECORD_USER_SCOPE("genzi::winograd_conv3x3");  // as attention(): one range, its transforms on every thread
  const at::Tensor x = x_in.contiguous();
  Geometry g{.batch = x.size(0), .channels = x.size(1), .outputs = weight.size(0), .height = x.size(2),
             .width = x.size(3), .tiles_y = (x.size(2) + kTile - 1) / kTile, .tiles_x = (x.size(3) + kTile - 1) / kTile};
  const at::Tensor u = transform_filters(weight.contiguous());
  const at::Tensor bias = bias_in.defined() ? bias_in.contiguous() : at::Tensor();
  at::Tensor y = at::empty({g.batch, g.outputs, g.height, g.width}, x.options());

  const std::int64_t bytes_per_row = kPoints * (g.channels + g.outputs) * g.tiles_x * std::int64_t(sizeof(float));
  const std::int64_t min_rows = (kMinChunkTiles + g.tiles_x - 1) / g.tiles_x;
  const std::int64_t chunk_rows = std::min(g.tile_rows(), std::max(min_rows, kChunkBytes / bytes_per_row));
  const std::int64_t chunk_tiles = chunk_rows * g.tiles_x;
  at::Tensor v = at::empty({kPoints, g.channels, chunk_tiles}, x.options());
  at::Tensor m = at::empty({kPoints, g.outputs, chunk_tiles}, x.options());
  for (std::int64_t first = 0; first < g.tile_rows(); first += chunk_rows) {
    const std::int64_t rows = std::min(chunk_rows, g.tile_rows() - first);
    transform_inputs(x.data_ptr<float>(), g, first, rows, v.data_ptr<float>(), chunk_tiles);
    if (rows == chunk_rows) {
      at::bmm_out(m, u, v);
    } else {
      m = at::bmm(u, v.narrow(2, 0, rows * g.tiles_x)).contiguous();
    }
    transform_outputs(m.data_ptr<float>(), m.size(2), bias.defined() ? bias.data_ptr<float>() : nullptr, g, first,
                      rows, y.data_ptr<float>());
  }
  return y;
}

}  // namespace genzi::nn
