#include "genzi/body/model_data.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"
#include "synthetic_model.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::body {
namespace {

using genzi::test::expect_error;

std::filesystem::path write(const std::filesystem::path& dir, const std::string& name, const NpzArchive& archive) {
  write_npz(dir / name, archive, /*compress=*/false);
  return dir / name;
}

TEST(ModelData, LoadsTheLayoutAndRoundTrips) {
  const auto dir = test::scratch_dir("body_model_data_load");
  const NpzArchive archive = test::synthetic_model_npz({});
  const auto path = write(dir, "standin_FEMALE.npz", archive);

  const ModelData d = load_model_data(path);
  EXPECT_EQ(d.kind, ModelKind::standin);
  EXPECT_STREQ(model_kind_name(d.kind), "standin");
  EXPECT_EQ(d.gender, "female");
  EXPECT_EQ(d.num_vertices(), 300);
  EXPECT_EQ(d.num_faces(), 500);
  EXPECT_EQ(d.num_joints(), 55);
  EXPECT_TRUE(d.has_hand_pca());
  EXPECT_EQ(d.dtype(), at::kFloat);
  EXPECT_EQ(d.faces.scalar_type(), at::kLong);
  EXPECT_EQ(d.parent_list[0], -1);
  EXPECT_EQ(d.parent_list[20], 18);  // left wrist <- left elbow
  EXPECT_EQ(d.parent_list[25], 20);  // left index1 <- left wrist
  EXPECT_EQ(d.parent_list[54], 53);
  EXPECT_EQ(d.parents[0].item<int64_t>(), -1);
  EXPECT_EQ(d.num_shape_components, 10);
  EXPECT_EQ(d.expression_offset, 10);
  EXPECT_EQ(d.num_expression_components, 10);
  EXPECT_TRUE(at::equal(d.vertex_joint_ids, to_tensor(archive.at("genzi_vertex_joint_ids"))));

  // posedirs is stored as smplx keeps it: (P, V*3), posedirs[p, 3v + k] = file[v, k, p].
  ASSERT_EQ(d.posedirs.sizes(), (at::IntArrayRef{486, 900}));
  const at::Tensor file_posedirs = to_tensor(archive.at("posedirs"));
  EXPECT_FLOAT_EQ(d.posedirs[7][3 * 12 + 2].item<float>(), file_posedirs[12][2][7].item<float>());

  // float64 keeps the file's doubles exactly.
  const ModelData d64 = load_model_data(path, {.dtype = at::kDouble});
  EXPECT_TRUE(at::equal(d64.v_template, to_tensor(archive.at("v_template"))));
  EXPECT_TRUE(at::equal(d64.shapedirs, to_tensor(archive.at("shapedirs"))));

  // model_data_to_npz writes a file that loads back to the same holder.
  const ModelData again = load_model_data(write(dir, "again_MALE.npz", model_data_to_npz(d64)), {.dtype = at::kDouble});
  EXPECT_EQ(again.gender, "male");
  EXPECT_EQ(again.kind, ModelKind::standin);
  for (auto member : {&ModelData::v_template, &ModelData::faces, &ModelData::shapedirs, &ModelData::posedirs,
                      &ModelData::j_regressor, &ModelData::lbs_weights, &ModelData::parents, &ModelData::hands_components_left,
                      &ModelData::hands_mean_right, &ModelData::lmk_faces_idx, &ModelData::lmk_bary_coords,
                      &ModelData::vertex_joint_ids})
    EXPECT_TRUE(at::equal(again.*member, d64.*member));

  const ModelData converted = d64.to(c10::Device(c10::kCPU), at::kFloat);
  EXPECT_EQ(converted.shapedirs.scalar_type(), at::kFloat);
  EXPECT_EQ(converted.faces.scalar_type(), at::kLong);
}

TEST(ModelData, ShapeComponentLayouts) {
  struct Case {
    int64_t components, shape, offset, expression;
  };
  // v1.1: 300 body + 100 expression; v1.0 (20) and shorter: 10 body, expression from column 10.
  for (const Case c : {Case{400, 300, 300, 100}, Case{20, 10, 10, 10}, Case{12, 10, 10, 2}, Case{10, 10, 10, 0}}) {
    test::SyntheticSpec spec;
    spec.shape_components = c.components;
    spec.vertices = 80;
    spec.faces = 100;
    const ModelData d = model_data_from_npz(test::synthetic_model_npz(spec), "mem.npz");
    EXPECT_EQ(d.num_shape_components, c.shape) << c.components;
    EXPECT_EQ(d.expression_offset, c.offset) << c.components;
    EXPECT_EQ(d.num_expression_components, c.expression) << c.components;
  }
  test::SyntheticSpec no_hands;
  no_hands.hands = false;
  EXPECT_FALSE(model_data_from_npz(test::synthetic_model_npz(no_hands), "mem.npz").has_hand_pca());
}

TEST(ModelData, ErrorsNameTheFileKeyAndShape) {
  const auto dir = test::scratch_dir("body_model_data_errors");
  const NpzArchive good = test::synthetic_model_npz({});
  auto broken = [&](const std::function<void(NpzArchive&)>& edit) {
    NpzArchive a = good;
    edit(a);
    const auto path = write(dir, "model.npz", a);
    return [path] { load_model_data(path); };
  };
  auto zeros = [](std::vector<int64_t> shape) {
    int64_t n = 1;
    for (int64_t s : shape) n *= s;
    return NdArray::from_doubles(shape, std::vector<double>(n, 0.0));
  };

  expect_error(broken([](NpzArchive& a) { a.erase("posedirs"); }),
               {"model.npz", "'posedirs'", "missing", "(V, 3, (J-1)*9) = (300, 3, 486)"});
  expect_error(broken([&](NpzArchive& a) { a["weights"] = zeros({300, 54}); }),
               {"model.npz", "'weights'", "wrong shape", "(300, 54)", "(V, J) = (300, 55)"});
  expect_error(broken([&](NpzArchive& a) { a["shapedirs"] = zeros({300, 3, 5}); }), {"'shapedirs'", "S >= 10"});
  expect_error(broken([&](NpzArchive& a) { a["shapedirs"] = zeros({299, 3, 20}); }),
               {"'shapedirs'", "(299, 3, 20)", "(V, 3, S) = (300, 3, 20)"});
  expect_error(broken([&](NpzArchive& a) { a["J_regressor"] = zeros({55, 301}); }), {"'J_regressor'", "(J, V) = (55, 300)"});
  expect_error(broken([&](NpzArchive& a) { a["kintree_table"] = zeros({2, 54}); }), {"'kintree_table'", "(2, J) = (2, 55)"});
  expect_error(broken([&](NpzArchive& a) { a["v_template"] = zeros({300, 2}); }), {"'v_template'", "(V, 3) = (300, 3)"});
  expect_error(broken([&](NpzArchive& a) { a["hands_componentsl"] = zeros({12, 45}); }), {"'hands_componentsl'", "(45, 45)"});
  expect_error(broken([&](NpzArchive& a) { a["lmk_faces_idx"] = NdArray::from_ints({50}, std::vector<int64_t>(50, 0)); }),
               {"'lmk_faces_idx'", "(51,)"});
  expect_error(broken([](NpzArchive& a) { a.erase("hands_meanr"); }), {"'hands_meanr'", "missing", "(45,)"});
  expect_error(broken([](NpzArchive& a) { a.erase("genzi_vertex_joint_ids"); }), {"'genzi_vertex_joint_ids'", "missing", "(21,)"});
  expect_error(broken([](NpzArchive& a) {
                 a.erase("genzi_vertex_joint_ids");
                 a.erase("genzi_standin");
               }),
               {"'v_template'", "vertex ids", "genzi_standin"});
  expect_error(broken([](NpzArchive& a) {
                 std::vector<int64_t> faces = a["f"].to_ints();
                 faces[7] = 300;
                 a["f"] = NdArray::from_ints({500, 3}, faces, DType::u32);
               }),
               {"'f'", "index out of range", "300", "V = 300"});
  expect_error(broken([](NpzArchive& a) {
                 std::vector<double> v = a["v_template"].to_doubles();
                 v[4] = std::numeric_limits<double>::quiet_NaN();
                 a["v_template"] = NdArray::from_doubles({300, 3}, v);
               }),
               {"'v_template'", "NaN"});
  expect_error(broken([](NpzArchive& a) {
                 std::vector<int64_t> tree = a["kintree_table"].to_ints();
                 tree[5] = 9;  // right knee below spine3: parents must come first
                 a["kintree_table"] = NdArray::from_ints({2, 55}, tree);
               }),
               {"'kintree_table'", "parent", "joint 5"});

  // Containers: the official pickle, a non-zip, a missing file.
  write_file_atomically(dir / "SMPLX_NEUTRAL.pkl", std::string{'\x80', '\x02', '}', 'q', '\0', '.'});
  expect_error([&] { load_model_data(dir / "SMPLX_NEUTRAL.pkl"); }, {"SMPLX_NEUTRAL.pkl", ".pkl", "use the .npz"});
  write_file_atomically(dir / "text.npz", "v_template = 1\n");
  expect_error([&] { load_model_data(dir / "text.npz"); }, {"text.npz", "not an .npz"});
  expect_error([&] { load_model_data(dir / "absent.npz"); }, {"absent.npz", "cannot open"});
  expect_error([&] { load_model_data(dir / "model.npz", {.dtype = at::kHalf}); }, {"float32 | float64"});
}

}  // namespace
}  // namespace genzi::body
