#include "genzi/scene/prox_sdf.h"

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"
#include "test_paths.h"

namespace genzi::scene {
namespace {

SdfGrid make_grid(int nx, int ny, int nz) {
  SdfGrid grid;
  grid.min = {-1.25, 0.5, -0.123456789};
  grid.max = {2.75, 4.5, 2.876543211};
  grid.dim_x = nx;
  grid.dim_y = ny;
  grid.dim_z = nz;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> value(-2.f, 2.f);
  grid.values.resize(grid.num_voxels());
  for (float& v : grid.values) v = value(rng);
  return grid;
}

void expect_same(const SdfGrid& a, const SdfGrid& b) {
  EXPECT_EQ(a.dim_x, b.dim_x);
  EXPECT_EQ(a.dim_y, b.dim_y);
  EXPECT_EQ(a.dim_z, b.dim_z);
  EXPECT_EQ(a.min, b.min);
  EXPECT_EQ(a.max, b.max);
  EXPECT_EQ(a.values, b.values);
}

TEST(ProxSdf, RoundTripsCubicAndPerAxisGrids) {
  const auto dir = test::scratch_dir("prox_sdf_round_trip");
  const SdfGrid cubic = make_grid(6, 6, 6);
  write_prox_sdf(dir, "room", cubic);
  EXPECT_TRUE(std::filesystem::exists(dir / "room_sdf.npy"));
  const std::string json = read_file(dir / "room.json");
  EXPECT_NE(json.find("\"dim\": 6"), std::string::npos) << json;  // PROX's own form
  const NdArray stored = read_npy(dir / "room_sdf.npy");
  EXPECT_EQ(stored.dtype, DType::f32);
  EXPECT_EQ(stored.shape, (std::vector<std::int64_t>{6, 6, 6}));
  expect_same(read_prox_sdf(dir / "room.json"), cubic);

  const SdfGrid boxy = make_grid(5, 7, 4);
  write_prox_sdf(dir, "box", boxy);
  EXPECT_NE(read_file(dir / "box.json").find("\"dim\": ["), std::string::npos);
  EXPECT_EQ(read_npy(dir / "box_sdf.npy").shape, (std::vector<std::int64_t>{5, 7, 4}));
  expect_same(read_prox_sdf(dir / "box.json"), boxy);

  // PROX stores D^3 values that readers reshape: a flat array of the right size is accepted.
  write_npy(dir / "flat_sdf.npy", NdArray::from_floats({216}, cubic.values));
  write_file_atomically(dir / "flat.json", read_file(dir / "room.json"));
  expect_same(read_prox_sdf(dir / "flat.json"), cubic);
}

TEST(ProxSdf, CellCentredReadingMovesTheNodesHalfACellIn) {
  const auto dir = test::scratch_dir("prox_sdf_cell_centred");
  SdfGrid grid = make_grid(4, 4, 4);
  grid.min = {0, 0, 0};
  grid.max = {4, 8, 2};
  write_prox_sdf(dir, "prox", grid);
  const SdfGrid centred = read_prox_sdf(dir / "prox.json", {.align_corners = false});
  // voxel_size = (max - min) / dim; node i at min + (i + 0.5) * voxel_size.
  EXPECT_EQ(centred.min, Eigen::Vector3d(0.5, 1.0, 0.25));
  EXPECT_EQ(centred.max, Eigen::Vector3d(3.5, 7.0, 1.75));
  EXPECT_EQ(centred.values, grid.values);
  // Sampling at cell centre (i + 0.5) * voxel_size returns node i, as grid_sample(align_corners=False) does.
  EXPECT_NEAR(sample(centred, Eigen::Vector3f(1.5f, 3.0f, 0.75f)), grid.at(1, 1, 1), 1e-6f);
}

TEST(ProxSdf, MalformedInputNamesTheFileAndField) {
  const auto dir = test::scratch_dir("prox_sdf_bad");
  const SdfGrid grid = make_grid(3, 3, 3);
  write_prox_sdf(dir, "ok", grid);
  const auto expect_error = [&](const std::string& json, const std::string& field,
                                const std::function<void()>& prepare = nullptr) {
    write_file_atomically(dir / "bad.json", json);
    write_npy(dir / "bad_sdf.npy", NdArray::from_floats({3, 3, 3}, grid.values));
    if (prepare) prepare();
    try {
      read_prox_sdf(dir / "bad.json");
      ADD_FAILURE() << "no error for " << json;
    } catch (const Error& e) {
      EXPECT_NE(e.context().file.find("bad"), std::string::npos) << e.what();
      EXPECT_EQ(e.context().field, field) << e.what();
    }
  };
  expect_error(R"({"dim": 3, "max": [1, 1, 1]})", "min");
  expect_error(R"({"dim": 3, "min": [0, 0, 0], "max": [1, 1]})", "max");
  expect_error(R"({"dim": 3, "min": [0, 0, "a"], "max": [1, 1, 1]})", "min[2]");
  expect_error(R"({"min": [0, 0, 0], "max": [1, 1, 1]})", "dim");
  expect_error(R"({"dim": 1.5, "min": [0, 0, 0], "max": [1, 1, 1]})", "dim");
  expect_error(R"({"dim": [3, 3], "min": [0, 0, 0], "max": [1, 1, 1]})", "dim");
  expect_error(R"({"dim": 4, "min": [0, 0, 0], "max": [1, 1, 1]})", "shape");
  expect_error(R"({"dim": 3, "min": [0, 0, 0], "max": [1, 0, 1]})", "min/max y");
  expect_error(R"({"dim": 3, "min": [0, 0, 0], "max": [1, 1, 1]})", "dtype", [&] {
    write_npy(dir / "bad_sdf.npy", NdArray::from_ints({3, 3, 3}, std::vector<std::int64_t>(27, 1), DType::i32));
  });
  expect_error(R"({"dim": 3, "min": [0, 0, 0], "max": [1, 1, 1]})", "", [&] {
    std::filesystem::remove(dir / "bad_sdf.npy");
  });
  expect_error(R"({"dim": 3, "min": [0, 0, 0)", "");
  EXPECT_THROW(read_prox_sdf(dir / "missing.json"), Error);
  // A malformed grid is refused before anything is written.
  SdfGrid broken = grid;
  broken.values.pop_back();
  EXPECT_THROW(write_prox_sdf(dir, "broken", broken), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "broken_sdf.npy"));
}

}  // namespace
}  // namespace genzi::scene
