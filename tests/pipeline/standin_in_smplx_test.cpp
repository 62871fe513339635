// The field's own body code opens genzi's results as they are: the smplx package (0.1.28, in the oracle venv) loads
// the stand-in body unchanged from a model folder, as `smplx.create(DIR, model_type='smplx', ext='npz',
// use_pca=False, flat_hand_mean=True)` does with SMPL-X, and the exported smplx.npz poses it to genzi's human.obj.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "genzi/body/standin.h"
#include "genzi/core/builtin_configs.h"
#include "genzi/core/npy.h"
#include "genzi/pipeline/generate.h"
#include "genzi/scene/builtin_room.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::pipeline {
namespace {

namespace fs = std::filesystem;

// The `v x y z` lines of an OBJ file, in order.
std::vector<std::array<double, 3>> obj_vertices(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::array<double, 3>> vertices;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    std::array<double, 3> v{};
    fields >> v[0] >> v[1] >> v[2];
    vertices.push_back(v);
  }
  return vertices;
}

TEST(StandinInSmplx, ExportedParametersPoseTheStandinToHumanObj) {
  const fs::path dir = test::scratch_dir("standin_in_smplx");
  GenerateRequest request;
  request.scene = kBuiltinRoom;
  request.prompt = "sitting on the bench";
  for (const scene::RoomAnchor& a : scene::builtin_room_anchors())
    if (a.name == "bench_seat") request.point_file = a.point;
  request.out_dir = dir / "run";
  request.config = Config::defaults();
  request.config.merge_yaml(demo_config_yaml, "configs/demo.yaml");
  request.config.set("views.max_views", "4");
  request.config.set("lift.steps", "[10, 10, 10, 10]");
  ASSERT_EQ(generate(request).status, "complete");
  const fs::path result = request.out_dir / "results" / "rank_00";

  // smplx's folder layout: <models>/smplx/SMPLX_<GENDER>.npz; the stand-in is neutral.
  fs::create_directories(dir / "models" / "smplx");
  body::write_standin_model(dir / "models" / "smplx" / "SMPLX_NEUTRAL.npz");
  ASSERT_NO_FATAL_FAILURE(test::run_oracle("smplx_parity.py", "reload --model '" + (dir / "models").string() +
                                                                  "' --params '" + (result / "smplx.npz").string() +
                                                                  "' --out '" + (dir / "reload.npz").string() + "'",
                                           dir));
  const NpzArchive reloaded = read_npz(dir / "reload.npz");
  const std::vector<double> vertices = reloaded.at("vertices").to_doubles();  // (1, V, 3)
  const std::vector<std::array<double, 3>> obj = obj_vertices(result / "human.obj");
  ASSERT_EQ(vertices.size(), 3 * obj.size());
  double largest = 0;
  for (std::size_t v = 0; v < obj.size(); ++v)
    for (std::size_t k = 0; k < 3; ++k) largest = std::max(largest, std::abs(vertices[3 * v + k] - obj[v][k]));
  // Both sides skin in float32, in different orders: a few 1e-7 m apart.
  EXPECT_LE(largest, 1e-5) << "max |smplx - human.obj| in metres";
}

}  // namespace
}  // namespace genzi::pipeline
