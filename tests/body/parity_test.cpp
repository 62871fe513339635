// Parity with smplx 0.1.28 (the test of record): tests/oracle/smplx_parity.py writes a synthetic model in
// the real SMPL-X v1.1 layout and sizes, runs smplx on it, and reloads our exports. The oracle venv is part
// of the test setup (scripts/setup-oracles.sh); without it these tests fail, they never skip.
#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/types.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tensor_compare.h"
#include "genzi/body/body_model.h"
#include "genzi/body/export.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/tensor_io.h"
#include "test_paths.h"

namespace genzi::body {
namespace {
using genzi::test::member;
using genzi::test::max_abs;

namespace fs = std::filesystem;

// Runs one sub-command of the oracle script; fails the test with its output when it does not succeed.
void run_oracle(const std::string& arguments, const fs::path& dir) {
  const fs::path python = GENZI_ORACLE_PYTHON;
  ASSERT_TRUE(fs::exists(python)) << "the oracle environment is missing (" << python
                                  << "): run scripts/setup-oracles.sh";
  const fs::path script = test::source_dir() / "tests/oracle/smplx_parity.py";
  const fs::path log = dir / "oracle.log";
  std::string command = "'";  // appended piecewise: GCC 12 misreports "literal" + std::string chains
  command += python.string();
  command += "' '" + script.string() + "' " + arguments + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_EQ(status, 0) << command << "\n" << read_file(log);
}

// Each case forwards a handful of bodies: one intra-op thread is faster than two fighting the oracle process
// (and ctest's other job) for the cores.
class SmplxParity : public ::testing::Test {
 protected:
  void SetUp() override { at::set_num_threads(1); }
};

TEST_F(SmplxParity, ForwardMatchesSmplx) {
  const fs::path dir = test::scratch_dir("body_smplx_parity");
  // smplx.create takes the model type from the file name, so it must start with SMPLX_.
  const fs::path model_path = dir / "SMPLX_NEUTRAL.npz";
  ASSERT_NO_FATAL_FAILURE(run_oracle("model --out '" + model_path.string() + "'", dir));
  ASSERT_NO_FATAL_FAILURE(
      run_oracle("forward --model '" + model_path.string() + "' --out '" + (dir / "forward.npz").string() + "'", dir));

  std::vector<std::string> skipped;
  const NpzArchive model_file = read_npz(model_path, &skipped);
  EXPECT_EQ(skipped.size(), 2u);  // joint2num and part2num are pickled
  const ModelData data32 = model_data_from_npz(model_file, model_path, {.dtype = at::kFloat});
  // smplx in float64 still rounds most buffers through float32 first (to_np's default dtype): v_template,
  // shapedirs, posedirs, J_regressor and weights; the hand PCA and landmark weights it takes in float64.
  // The float64 comparison feeds the C++ model the same values, so only the arithmetic is compared.
  ModelData data64 = data32.to(c10::Device(c10::kCPU), at::kDouble);
  auto file64 = [&](const char* key) { return member(model_file, key).to(at::kDouble); };
  data64.hands_components_left = file64("hands_componentsl");
  data64.hands_components_right = file64("hands_componentsr");
  data64.hands_mean_left = file64("hands_meanl");
  data64.hands_mean_right = file64("hands_meanr");
  data64.lmk_bary_coords = file64("lmk_bary_coords");
  EXPECT_EQ(data32.kind, ModelKind::smplx);
  EXPECT_EQ(data32.num_vertices(), 10475);
  EXPECT_EQ(data32.num_faces(), 20908);
  EXPECT_EQ(data32.num_shape_components, 300);
  EXPECT_EQ(data32.num_expression_components, 100);

  const NpzArchive oracle = read_npz(dir / "forward.npz");
  const int64_t configs = member(oracle, "num_configs").item<int64_t>();
  ASSERT_GE(configs, 5);
  for (int64_t c = 0; c < configs; ++c) {
    std::string prefix = "c";
    prefix += std::to_string(c);
    prefix += '_';
    auto get = [&](const char* key) { return member(oracle, prefix + key); };
    const bool f64 = get("float64").item<int64_t>() != 0;
    const at::ScalarType dtype = f64 ? at::kDouble : at::kFloat;
    BodyModelOptions options;
    options.use_pca = get("use_pca").item<int64_t>() != 0;
    options.num_pca_comps = get("num_pca_comps").item<int64_t>();
    options.flat_hand_mean = get("flat_hand_mean").item<int64_t>() != 0;
    options.num_betas = get("betas").size(1);
    options.num_expression = get("expression").size(1);
    const BodyModel model(f64 ? data64 : data32, options);

    BodyParams p;
    p.betas = get("betas").to(dtype);
    p.expression = get("expression").to(dtype);
    p.global_orient = get("global_orient").to(dtype);
    p.body_pose = get("body_pose").to(dtype);
    p.jaw_pose = get("jaw_pose").to(dtype);
    p.leye_pose = get("leye_pose").to(dtype);
    p.reye_pose = get("reye_pose").to(dtype);
    p.left_hand_pose = get("left_hand_pose").to(dtype);
    p.right_hand_pose = get("right_hand_pose").to(dtype);
    p.transl = get("transl").to(dtype);
    const BodyOutput out = model.forward(p);

    const double tolerance = f64 ? 1e-10 : 1e-5;  // metres
    const double vertex_error = max_abs(out.vertices, get("vertices"));
    const double joint_error = max_abs(out.joints, get("joints"));
    EXPECT_LE(vertex_error, tolerance) << "config " << c;
    EXPECT_LE(joint_error, tolerance) << "config " << c;
    EXPECT_LE(max_abs(out.full_pose.reshape({-1, 165}), get("full_pose")), f64 ? 1e-12 : 1e-6) << "config " << c;
    ASSERT_EQ(out.joints.sizes(), get("joints").sizes());
    std::printf("config %lld (%s, pca %s/%lld, flat %s, batch %lld): max |dv| %.3g m, max |dj| %.3g m\n",
                static_cast<long long>(c), f64 ? "f64" : "f32", options.use_pca ? "on" : "off",
                static_cast<long long>(options.num_pca_comps), options.flat_hand_mean ? "yes" : "no",
                static_cast<long long>(p.betas.size(0)), vertex_error, joint_error);
  }
  if (!HasFailure()) fs::remove_all(dir);  // 120 MB of synthetic model; kept for a look when something failed
}

TEST_F(SmplxParity, ExportReloadsInSmplx) {
  const fs::path dir = test::scratch_dir("body_smplx_export");
  const fs::path model_path = dir / "SMPLX_FEMALE.npz";
  ASSERT_NO_FATAL_FAILURE(run_oracle("model --seed 5 --out '" + model_path.string() + "'", dir));

  // GenZI's body model settings: 12 PCA hand components over the relaxed mean (reference-spec §6.1).
  const BodyModel model = BodyModel::load(model_path, {.num_betas = 10, .num_expression = 10, .use_pca = true,
                                                       .num_pca_comps = 12, .flat_hand_mean = false});
  EXPECT_EQ(model.data().gender, "female");
  at::manual_seed(8);
  BodyParams p;
  p.betas = at::randn({2, 10});
  p.expression = at::randn({2, 10});
  p.global_orient = at::randn({2, 3});
  p.body_pose = at::randn({2, 63}) * 0.4;
  p.jaw_pose = at::randn({2, 3}) * 0.2;
  p.leye_pose = at::randn({2, 3}) * 0.2;
  p.reye_pose = at::randn({2, 3}) * 0.2;
  p.left_hand_pose = at::randn({2, 12});
  p.right_hand_pose = at::randn({2, 12});
  p.transl = at::randn({2, 3});
  const BodyOutput out = model.forward(p);

  const SmplxParams exported = export_params(model, p);
  EXPECT_EQ(exported.body_pose.cols(), 63);
  EXPECT_EQ(exported.left_hand_pose.cols(), 45);
  EXPECT_EQ(exported.gender, "female");
  write_params_npz(dir / "params.npz", exported);
  write_params_json(dir / "params.json", exported);
  ASSERT_NO_FATAL_FAILURE(run_oracle("reload --model '" + model_path.string() + "' --params '" +
                                         (dir / "params.npz").string() + "' --out '" + (dir / "reload.npz").string() + "'",
                                     dir));
  const NpzArchive reloaded = read_npz(dir / "reload.npz");
  EXPECT_LE(max_abs(member(reloaded, "vertices"), out.vertices), 1e-5);
  EXPECT_LE(max_abs(member(reloaded, "joints"), out.joints), 1e-5);

  // The JSON twin poses the same bodies here, through the options it states.
  const SmplxParams from_json = read_params_json(dir / "params.json");
  const BodyModel flat(model.data(), model_options_for(from_json));
  EXPECT_FALSE(flat.options().use_pca);
  EXPECT_TRUE(flat.options().flat_hand_mean);
  EXPECT_LE(max_abs(flat.forward(to_body_params(from_json, flat)).vertices, out.vertices), 1e-5);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace genzi::body
