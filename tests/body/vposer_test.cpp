// VPoser v2: the layout against the shared manifest, parity with the independent numpy oracle
// (tests/oracle/vposer_oracle.py; human_body_prior's VPoser v2 is not installable from PyPI) for weights read
// from a Lightning .ckpt, npz exports with and without the prefix and safetensors, the torch.save reader on
// views and dtypes, strict loading errors, and gradients.
#include "tensor_compare.h"
#include "genzi/body/vposer.h"

#include <gtest/gtest.h>

#include "test_errors.h"
#include <torch/types.h>
#include <torch/utils.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "genzi/body/pose_space.h"
#include "genzi/body/torch_checkpoint.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"
#include "genzi/core/tensor_io.h"
#include "test_paths.h"
#include "vposer_oracle.h"

namespace genzi::body {
namespace {
using genzi::test::member;
using genzi::test::max_abs;

namespace fs = std::filesystem;

using genzi::test::error_of;

// V02_05-shaped random weights (not trained), with the prefix or without.
std::map<std::string, at::Tensor> random_state_dict(const std::string& prefix, at::ScalarType dtype = at::kFloat) {
  torch::manual_seed(3);
  std::map<std::string, at::Tensor> sd;
  for (const auto& spec : vposer_weight_specs()) {
    const std::string name(spec.name);
    at::Tensor t;
    if (name.ends_with("num_batches_tracked")) t = torch::tensor(int64_t{100});
    else if (name.ends_with("running_var")) t = 0.5 + torch::rand(spec.shape, torch::TensorOptions().dtype(dtype));
    else t = 0.05 * torch::randn(spec.shape, torch::TensorOptions().dtype(dtype));
    sd.emplace(prefix + name, t);
  }
  return sd;
}

TEST(Vposer, WeightSpecsMatchTheCheckpointManifest) {
  std::ifstream in(test::test_data_dir() / "manifests" / "vposer_v2_ckpt_state_dict.tsv");
  ASSERT_TRUE(in) << "missing manifest under " << test::test_data_dir();
  std::vector<std::pair<std::string, std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    rows.emplace_back(line.substr(0, tab), line.substr(tab + 1));
  }
  const auto& specs = vposer_weight_specs();
  ASSERT_EQ(rows.size(), specs.size());
  int64_t elements = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(rows[i].first, std::string(kVposerKeyPrefix) + std::string(specs[i].name));
    std::string shape = "[";
    int64_t n = 1;
    for (std::size_t d = 0; d < specs[i].shape.size(); ++d) {
      shape += (d ? ", " : "") + std::to_string(specs[i].shape[d]);
      n *= specs[i].shape[d];
    }
    EXPECT_EQ(rows[i].second, shape + "]") << rows[i].first;
    elements += n;
  }
  EXPECT_EQ(elements, 937404);
}

TEST(Vposer, MatchesTheNumpyOracleFromEveryFormat) {
  const fs::path dir = test::scratch_dir("body_vposer_parity");
  ASSERT_NO_FATAL_FAILURE(test_support::run_vposer_oracle("make --out '" + dir.string() + "'", dir));

  const Vposer from_ckpt = Vposer::load(dir / "vposer.ckpt");
  const Vposer from_prefixed = Vposer::load(dir / "vposer_prefixed.npz");
  const Vposer from_plain = Vposer::load(dir / "vposer_plain.npz");
  std::map<std::string, at::Tensor> prefixed;
  for (const auto& [name, t] : from_plain.weights()) prefixed.emplace(std::string(kVposerKeyPrefix) + name, t);
  for (const char* bn : {"encoder_net.1", "encoder_net.4"}) {  // the BatchNorm counters weights() leaves out
    prefixed.emplace(std::string(kVposerKeyPrefix) + bn + ".num_batches_tracked", torch::tensor(int64_t{1}));
  }
  prefixed.emplace("bm_train.v_template", torch::zeros({4, 3}));  // ignored beside prefixed keys
  save_safetensors(dir / "vposer.safetensors", prefixed);
  const Vposer from_safetensors = Vposer::load(dir / "vposer.safetensors");
  ASSERT_EQ(from_ckpt.weights().size(), 24u);  // 26 less the two BatchNorm counters
  for (const auto& [name, t] : from_ckpt.weights()) {
    EXPECT_TRUE(torch::equal(t, from_prefixed.weights().at(name))) << name;
    EXPECT_TRUE(torch::equal(t, from_plain.weights().at(name))) << name;
    EXPECT_TRUE(torch::equal(t, from_safetensors.weights().at(name))) << name;
  }

  const NpzArchive oracle = read_npz(dir / "forward.npz");
  const at::Tensor z = member(oracle, "z");
  const at::Tensor pose = member(oracle, "pose");
  ASSERT_EQ(z.scalar_type(), at::kFloat);
  const VposerPose decoded = from_ckpt.decode(z);
  ASSERT_EQ(decoded.pose_body_matrot.sizes(), (at::IntArrayRef{8, 21, 3, 3}));
  ASSERT_EQ(decoded.pose_body.sizes(), (at::IntArrayRef{8, 21, 3}));
  // float32 against the oracle's float64: the decoder's 512-wide sums round differently with the thread count
  // (1.07e-5 at most on two threads, under 1e-5 on one), so the bound leaves room for both.
  constexpr double kFloat32Tolerance = 2e-5;
  EXPECT_LT(max_abs(decoded.pose_body_matrot, member(oracle, "matrot")), kFloat32Tolerance);
  EXPECT_LT(max_abs(decoded.pose_body, member(oracle, "aa")), kFloat32Tolerance);
  const VposerPosterior posterior = from_ckpt.encode(pose);
  EXPECT_LT(max_abs(posterior.mean, member(oracle, "mean")), kFloat32Tolerance);
  EXPECT_LT(max_abs(posterior.scale, member(oracle, "scale")), kFloat32Tolerance);
  EXPECT_TRUE(torch::equal(from_ckpt.encode(pose.view({8, 21, 3})).mean, posterior.mean));
  EXPECT_LT(max_abs(from_ckpt.decode(z.narrow(0, 2, 1)).pose_body[0], decoded.pose_body[2]), 1e-5);  // batch of 1

  // In float64 the only differences left are rounding.
  const Vposer f64 = Vposer::load(dir / "vposer.ckpt", {.dtype = at::kDouble});
  const VposerPose decoded64 = f64.decode(z.to(at::kDouble));
  EXPECT_LT(max_abs(decoded64.pose_body_matrot, member(oracle, "matrot")), 1e-9);
  EXPECT_LT(max_abs(decoded64.pose_body, member(oracle, "aa")), 1e-9);
  const VposerPosterior posterior64 = f64.encode(pose.to(at::kDouble));
  EXPECT_LT(max_abs(posterior64.mean, member(oracle, "mean")), 1e-9);
  EXPECT_LT(max_abs(posterior64.scale, member(oracle, "scale")), 1e-9);
  EXPECT_NE(error_of([&] { f64.decode(z); }).find("dtype and device"), std::string::npos);
  EXPECT_NE(error_of([&] { f64.decode(z.to(at::kDouble).narrow(1, 0, 31)); }).find("(B, 32)"), std::string::npos);

  // The torch.save reader on everything torch.save can store in a state dict.
  const auto tensors = read_torch_checkpoint_tensors(dir / "views.pt");
  const NpzArchive expected = read_npz(dir / "views_expected.npz");
  EXPECT_EQ(tensors.size(), expected.size());
  EXPECT_EQ(tensors.count("not_a_tensor"), 0u);
  for (const auto& [name, array] : expected) {
    ASSERT_EQ(tensors.count(name), 1u) << name;
    const at::Tensor& t = tensors.at(name);
    const at::Tensor e = to_tensor(array);
    EXPECT_TRUE(t.is_contiguous()) << name;
    ASSERT_EQ(t.sizes(), e.sizes()) << name;
    EXPECT_TRUE(torch::equal(t.to(e.scalar_type()), e)) << name;
  }
  EXPECT_EQ(tensors.at("f16").scalar_type(), at::kHalf);
  EXPECT_EQ(tensors.at("bf16").scalar_type(), at::kBFloat16);
  EXPECT_EQ(tensors.at("bool").scalar_type(), at::kBool);
  EXPECT_EQ(tensors.at("i16").scalar_type(), at::kShort);
  EXPECT_EQ(tensors.at("scalar").dim(), 0);
  const auto from_gpu = read_torch_checkpoint_tensors(dir / "views_cuda.pt");  // torch.cuda.*Storage on cuda:0
  ASSERT_EQ(from_gpu.size(), tensors.size());
  for (const auto& [name, t] : tensors) {
    EXPECT_TRUE(from_gpu.at(name).device().is_cpu()) << name;
    EXPECT_TRUE(torch::equal(from_gpu.at(name), t)) << name;
  }
  EXPECT_TRUE(read_torch_checkpoint_tensors(dir / "views.pt", "").empty());  // the top level holds no tensors
  EXPECT_NE(error_of([&] { read_torch_checkpoint_tensors(dir / "views.pt", "model"); }).find("keys: state_dict, meta"),
            std::string::npos);
}

TEST(Vposer, LoadingIsStrictWithClearErrors) {
  const std::string p(kVposerKeyPrefix);
  std::map<std::string, at::Tensor> sd = random_state_dict(p);
  sd.emplace("bm_train.shapedirs", torch::zeros({3, 3}));  // not the model's: ignored
  EXPECT_NO_THROW(Vposer::from_state_dict(sd, "ok"));

  auto broken = sd;
  broken.erase(p + "decoder_net.5.bias");
  broken.emplace(p + "decoder_net.9.weight", torch::zeros({1}));
  broken[p + "encoder_net.2.weight"] = torch::zeros({512, 64});
  const std::string message = error_of([&] { Vposer::from_state_dict(broken, "bad.ckpt"); });
  EXPECT_NE(message.find("bad.ckpt"), std::string::npos) << message;
  EXPECT_NE(message.find("missing: vp_model.decoder_net.5.bias"), std::string::npos) << message;
  EXPECT_NE(message.find("unexpected: vp_model.decoder_net.9.weight"), std::string::npos) << message;
  EXPECT_NE(message.find("vp_model.encoder_net.2.weight has shape [512, 64], expected [512, 63]"), std::string::npos) << message;
  EXPECT_EQ(message.find("bm_train"), std::string::npos) << message;

  auto plain = random_state_dict("");
  EXPECT_NO_THROW(Vposer::from_state_dict(plain, "plain"));
  plain.emplace("bm_train.shapedirs", torch::zeros({3, 3}));  // without prefixes every key is the model's
  EXPECT_NE(error_of([&] { Vposer::from_state_dict(plain, "plain"); }).find("unexpected: bm_train.shapedirs"),
            std::string::npos);
  auto integer = random_state_dict("");
  integer["decoder_net.0.bias"] = torch::zeros({512}, torch::kLong);
  EXPECT_NE(error_of([&] { Vposer::from_state_dict(integer, "int"); }).find("expected floating point"), std::string::npos);

  const fs::path dir = test::scratch_dir("body_vposer_errors");
  EXPECT_NE(error_of([&] { Vposer::load(dir / "absent.ckpt"); }).find("not found"), std::string::npos);
  write_file_atomically(dir / "weights.pkl", "x");
  EXPECT_NE(error_of([&] { Vposer::load(dir / "weights.pkl"); }).find(".ckpt, .npz or .safetensors"), std::string::npos);
  write_file_atomically(dir / "text.ckpt", "not a checkpoint at all");
  EXPECT_NE(error_of([&] { Vposer::load(dir / "text.ckpt"); }).find("not a torch.save zip archive"), std::string::npos);
  write_file_atomically(dir / "legacy.ckpt", std::string("\x80\x02\x8a\x0a\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19.", 15));
  EXPECT_NE(error_of([&] { Vposer::load(dir / "legacy.ckpt"); }).find("legacy torch.save format"), std::string::npos);
  NpzArchive npz;
  npz.emplace("x", NdArray::from_floats({1}, std::vector<float>{1.f}));
  write_npz(dir / "other.npz", npz);
  fs::copy_file(dir / "other.npz", dir / "other.ckpt");  // a zip, but no torch.save archive
  EXPECT_NE(error_of([&] { Vposer::load(dir / "other.ckpt"); }).find("other.ckpt"), std::string::npos);
  EXPECT_NE(error_of([&] { Vposer::load(dir / "other.npz"); }).find("missing: encoder_net.1.weight"), std::string::npos);
}

TEST(Vposer, DecodeAndEncodeAreDifferentiable) {
  const Vposer vposer = Vposer::from_state_dict(random_state_dict("", at::kDouble), "random", {.dtype = at::kDouble});
  torch::manual_seed(11);
  const auto f64 = torch::TensorOptions().dtype(at::kDouble);
  const at::Tensor weights = torch::randn({2, 21, 3}, f64);  // a random linear read-out of the decoded pose
  auto decode_loss = [&](const at::Tensor& z) { return (vposer.decode(z).pose_body * weights).sum(); };
  auto encode_loss = [&](const at::Tensor& x) {
    const VposerPosterior p = vposer.encode(x);
    return (p.mean * p.mean).sum() + p.scale.sum();
  };
  auto check = [](const std::function<at::Tensor(const at::Tensor&)>& f, const at::Tensor& x0) {
    const at::Tensor x = x0.clone().requires_grad_(true);
    f(x).backward();
    const at::Tensor direction = torch::randn_like(x0);
    const double h = 1e-6;
    const double numeric = (f(x0 + h * direction).item<double>() - f(x0 - h * direction).item<double>()) / (2 * h);
    const double analytic = (x.grad() * direction).sum().item<double>();
    EXPECT_NEAR(analytic, numeric, 1e-6 * std::max(1.0, std::abs(numeric)));
    EXPECT_GT(std::abs(analytic), 1e-6);
  };
  check(decode_loss, torch::randn({2, 32}, f64));
  check(encode_loss, 0.5 * torch::randn({2, 63}, f64));
  for (const auto& [name, t] : vposer.weights()) EXPECT_FALSE(t.requires_grad()) << name;
}

TEST(Vposer, PoseSpaceNamesRoundTrip) {
  for (const PoseSpace space : {PoseSpace::vposer, PoseSpace::axis_angle}) {
    EXPECT_EQ(parse_pose_space(pose_space_name(space)), space);
    EXPECT_FALSE(pose_space_description(space).empty());
  }
  EXPECT_EQ(pose_space_name(PoseSpace::vposer), "vposer");
  EXPECT_EQ(pose_space_name(PoseSpace::axis_angle), "axis_angle");
  EXPECT_NE(error_of([] { parse_pose_space("VPoser"); }).find("vposer or axis_angle"), std::string::npos);
}

}  // namespace
}  // namespace genzi::body
