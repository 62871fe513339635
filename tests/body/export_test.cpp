#include "genzi/body/export.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include <cstring>
#include <functional>
#include <sstream>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"
#include "synthetic_model.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::body {
namespace {

using genzi::test::expect_error;

BodyModel small_model(BodyModelOptions options) {
  return BodyModel(model_data_from_npz(test::synthetic_model_npz({}), "synthetic_MALE.npz"), options);
}

TEST(Export, ParamsRoundTripThroughJson) {
  const auto dir = test::scratch_dir("body_export_json");
  const BodyModel model = small_model({.use_pca = true, .num_pca_comps = 6, .flat_hand_mean = false});
  at::manual_seed(4);
  BodyParams p;
  p.betas = at::randn({1, 10});  // shared by both bodies
  p.global_orient = at::randn({2, 3});
  p.body_pose = at::randn({2, 63}) * 0.4;
  p.left_hand_pose = at::randn({2, 6});
  p.right_hand_pose = at::randn({2, 6});
  p.transl = at::randn({2, 3});
  const BodyOutput out = model.forward(p);

  const SmplxParams exported = export_params(model, p);
  EXPECT_EQ(exported.batch(), 2);
  EXPECT_EQ(exported.gender, "male");
  EXPECT_FALSE(exported.use_pca);
  EXPECT_TRUE(exported.flat_hand_mean);
  EXPECT_EQ(exported.betas.rows(), 2);
  EXPECT_EQ(exported.expression.cols(), 10);  // absent inputs are written as zeros
  EXPECT_EQ(exported.expression.norm(), 0.0);
  EXPECT_EQ(exported.jaw_pose.norm(), 0.0);
  // Hands: PCA expanded and the mean included.
  const at::Tensor left = at::matmul(p.left_hand_pose, model.data().hands_components_left.narrow(0, 0, 6)) +
                          model.data().hands_mean_left;
  EXPECT_NEAR(exported.left_hand_pose(1, 44), left[1][44].item<float>(), 1e-6);

  write_params_json(dir / "p.json", exported);
  const SmplxParams back = read_params_json(dir / "p.json");
  for (auto field : {&SmplxParams::betas, &SmplxParams::global_orient, &SmplxParams::body_pose, &SmplxParams::left_hand_pose,
                     &SmplxParams::right_hand_pose, &SmplxParams::jaw_pose, &SmplxParams::expression, &SmplxParams::transl})
    EXPECT_EQ(back.*field, exported.*field);  // exact: doubles print round-trip
  EXPECT_EQ(back.gender, "male");
  const BodyModel flat(model.data(), model_options_for(back));
  const at::Tensor again = flat.forward(to_body_params(back, flat)).vertices;
  EXPECT_LT((again - out.vertices).abs().max().item<float>(), 1e-5);
  // The hand convention must match the model it is fed to.
  expect_error([&] { to_body_params(back, model); }, {"hand convention", "model_options_for"});

  // Hand-written JSON: flat rows, PCA hands relative to the mean, missing arrays are zeros.
  write_file_atomically(dir / "hand.json",
                        R"({"gender": "male", "use_pca": true, "flat_hand_mean": false,
                            "left_hand_pose": [0.5, 0, 0, 0, 0, 0], "transl": [0, 1, 0]})");
  const SmplxParams hand = read_params_json(dir / "hand.json");
  EXPECT_EQ(hand.batch(), 1);
  const BodyModelOptions options = model_options_for(hand);
  EXPECT_TRUE(options.use_pca);
  EXPECT_EQ(options.num_pca_comps, 6);
  EXPECT_FALSE(options.flat_hand_mean);
  EXPECT_NO_THROW(BodyModel(model.data(), options).forward(to_body_params(hand, BodyModel(model.data(), options))));
}

TEST(Export, BlenderAnimationNpzHoldsThe55JointPoseRow) {
  const auto dir = test::scratch_dir("body_export_blender");
  const BodyModel model = small_model({.use_pca = false, .flat_hand_mean = true});
  at::manual_seed(5);
  BodyParams p;
  p.global_orient = at::randn({2, 3});
  p.body_pose = at::randn({2, 63});
  p.left_hand_pose = at::randn({2, 45});
  p.right_hand_pose = at::randn({2, 45});
  p.transl = at::randn({2, 3});
  const SmplxParams exported = export_params(model, p);
  write_blender_animation_npz(dir / "anim.npz", exported, 24.0);

  std::vector<std::string> skipped;
  const NpzArchive back = read_npz(dir / "anim.npz", &skipped);
  EXPECT_EQ(skipped, std::vector<std::string>{"gender.npy"});  // a string: the core reader names and skips it
  ASSERT_EQ(back.at("poses").shape, (std::vector<std::int64_t>{2, 165}));
  EXPECT_EQ(back.at("trans").shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(back.at("betas").shape, std::vector<std::int64_t>{10});
  EXPECT_DOUBLE_EQ(back.at("mocap_frame_rate").as_double(0), 24.0);
  const std::vector<double> poses = back.at("poses").to_doubles();
  // Row 1: global (0..2), body (3..65), jaw/eyes (66..74), left hand (75..119), right hand (120..164).
  EXPECT_NEAR(poses[165 + 0], exported.global_orient(1, 0), 1e-12);
  EXPECT_NEAR(poses[165 + 3 + 62], exported.body_pose(1, 62), 1e-12);
  EXPECT_NEAR(poses[165 + 75], exported.left_hand_pose(1, 0), 1e-12);
  EXPECT_NEAR(poses[165 + 164], exported.right_hand_pose(1, 44), 1e-12);
  EXPECT_NEAR(back.at("trans").as_double(3 + 2), exported.transl(1, 2), 1e-12);

  SmplxParams pca = exported;
  pca.use_pca = true;
  EXPECT_THROW(write_blender_animation_npz(dir / "bad.npz", pca), Error);
  EXPECT_THROW(write_blender_animation_npz(dir / "bad.npz", exported, 0.0), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.npz"));
}

TEST(Export, ParamFileErrors) {
  const auto dir = test::scratch_dir("body_export_errors");
  auto json = [&](const std::string& text) {
    write_file_atomically(dir / "p.json", text);
    return [path = dir / "p.json"] { read_params_json(path); };
  };
  expect_error(json(R"({"body_poses": [0]})"), {"p.json", "'body_poses'", "unknown key", "body_pose"});
  expect_error(json(R"({"body_pose": [0, 1]})"), {"'body_pose'", "wrong width", "63"});
  expect_error(json(R"({"transl": [[0, 0, 0], [1, 1]]})"), {"'transl'", "malformed"});
  expect_error(json(R"({"transl": [[0, 0, 0], [1, 1, 1]], "global_orient": [0, 0, 0]})"), {"p.json", "disagree"});
  expect_error(json(R"({"gender": "other"})"), {"'gender'", "neutral | male | female"});
  expect_error(json(R"({"transl": ["a", 0, 0]})"), {"'transl'", "malformed"});
  expect_error(json(R"({"model_type": "smplh"})"), {"'model_type'", "smplx"});
  expect_error(json("{\"transl\": [0, 0"), {"p.json", "invalid JSON"});
  expect_error([&] { read_params_json(dir / "absent.json"); }, {"absent.json"});

  SmplxParams pca;
  pca.use_pca = true;
  pca.left_hand_pose = ParamRows::Zero(1, 6);
  expect_error([&] { write_params_npz(dir / "p.npz", pca); }, {"p.npz", "full axis-angle hands"});
  EXPECT_FALSE(std::filesystem::exists(dir / "p.npz"));
}

TEST(Export, MeshesAsObjAndPly) {
  const auto dir = test::scratch_dir("body_export_mesh");
  const at::Tensor vertices = torch::tensor({0.0f, 0.0f, 0.0f, 1.5f, 0.0f, 0.0f, 0.0f, 0.25f, -2.0f, 1.0f, 1.0f, 1.0f}).view({1, 4, 3});
  const at::Tensor faces = torch::tensor({0, 1, 2, 1, 3, 2}, at::kLong).view({2, 3});

  write_mesh(dir / "m.obj", vertices, faces);
  std::istringstream obj(read_file(dir / "m.obj"));
  std::string line, text;
  int v = 0, f = 0;
  while (std::getline(obj, line)) {
    v += line.rfind("v ", 0) == 0;
    f += line.rfind("f ", 0) == 0;
    text += line + "\n";
  }
  EXPECT_EQ(v, 4);
  EXPECT_EQ(f, 2);
  EXPECT_NE(text.find("v 0 0.25 -2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("f 2 4 3\n"), std::string::npos) << text;  // 1-based

  write_mesh(dir / "m.PLY", vertices, faces);
  const std::string ply = read_file(dir / "m.PLY");
  const std::string end = "end_header\n";
  const std::size_t body = ply.find(end);
  ASSERT_NE(body, std::string::npos);
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(ply.find("element face 2\n"), std::string::npos);
  ASSERT_EQ(ply.size() - body - end.size(), 4 * 12 + 2 * 13);
  float y2 = 0;
  std::memcpy(&y2, ply.data() + body + end.size() + 2 * 12 + 4, 4);
  EXPECT_EQ(y2, 0.25f);
  std::int32_t last = 0;
  std::memcpy(&last, ply.data() + ply.size() - 4, 4);
  EXPECT_EQ(last, 2);

  expect_error([&] { write_mesh(dir / "m.stl", vertices, faces); }, {"m.stl", ".obj | .ply"});
  expect_error([&] { write_mesh(dir / "bad.obj", vertices, faces + 3); }, {"bad.obj", "face index out of range"});
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.obj"));
}

}  // namespace
}  // namespace genzi::body
