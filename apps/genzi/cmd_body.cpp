// genzi body info FILE: what a body model file holds (after the same checks every command makes).
// genzi body pose --model F --params P.json --out mesh.obj: pose it from a parameter file (the JSON twin
// that the export writes, see genzi/body/export.h) and write the mesh, OBJ or PLY by the extension.
// genzi body standin --out F.npz: write the generated, licence-free stand-in model.
#include <CLI/CLI.hpp>
#include <torch/types.h>
#include <torch/utils.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "genzi/body/body_model.h"
#include "genzi/body/export.h"
#include "genzi/body/standin.h"

namespace {

namespace body = genzi::body;

void run_info(const std::string& file) {
  const body::ModelData d = body::load_model_data(file);
  std::printf("model        %s\n", file.c_str());
  std::printf("kind         %s\n", body::model_kind_name(d.kind));
  std::printf("gender       %s\n", d.gender.c_str());
  std::printf("vertices     %lld\n", static_cast<long long>(d.num_vertices()));
  std::printf("faces        %lld\n", static_cast<long long>(d.num_faces()));
  std::printf("joints       %lld kinematic, %lld vertex joints, %lld landmarks (%lld outputs)\n",
              static_cast<long long>(d.num_joints()), static_cast<long long>(body::kNumVertexJoints),
              static_cast<long long>(body::kNumLandmarks), static_cast<long long>(body::kNumOutputJoints));
  std::printf("shape        %lld components\n", static_cast<long long>(d.num_shape_components));
  std::printf("expression   %lld components (shapedirs[..., %lld:%lld])\n",
              static_cast<long long>(d.num_expression_components), static_cast<long long>(d.expression_offset),
              static_cast<long long>(d.expression_offset + d.num_expression_components));
  std::printf("hand PCA     %s\n", d.has_hand_pca() ? "yes (45 components per hand, relaxed mean)" : "no (45-d axis-angle hands only)");
}

struct PoseArgs {
  std::string model;
  std::string params;
  std::string out;
};

void run_pose(const PoseArgs& args) {
  const body::SmplxParams params = body::read_params_json(args.params);
  const body::BodyModel model = body::BodyModel::load(args.model, body::model_options_for(params));
  torch::NoGradGuard no_grad;
  const body::BodyOutput out = model.forward(body::to_body_params(params, model));
  const int64_t batch = out.vertices.size(0);
  const std::filesystem::path target(args.out);
  for (int64_t b = 0; b < batch; ++b) {
    // One body: the path as given; several: name_0.obj, name_1.obj, ...
    const std::filesystem::path path =
        batch == 1 ? target
                   : target.parent_path() / (target.stem().string() + "_" + std::to_string(b) + target.extension().string());
    body::write_mesh(path, out.vertices[b], model.faces());
    std::printf("wrote %s (%lld vertices, %lld faces)\n", path.string().c_str(),
                static_cast<long long>(out.vertices.size(1)), static_cast<long long>(model.faces().size(0)));
  }
}

}  // namespace

void add_body_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("body", "SMPL-X body models: inspect, pose, write the stand-in");
  cmd->require_subcommand(1);

  auto info_file = std::make_shared<std::string>();
  CLI::App* info = cmd->add_subcommand("info", "check a model file and report its kind, sizes and components");
  info->add_option("file", *info_file, "SMPLX_{NEUTRAL,MALE,FEMALE}.npz or a stand-in npz")->required();
  info->callback([info_file] { run_info(*info_file); });

  auto pose_args = std::make_shared<PoseArgs>();
  CLI::App* pose = cmd->add_subcommand("pose", "pose a model from a parameter JSON and write the mesh");
  pose->add_option("--model", pose_args->model, "model npz")->required();
  pose->add_option("--params", pose_args->params, "parameters as written by the export (.json)")->required();
  pose->add_option("--out", pose_args->out, "mesh to write: .obj or .ply (name_<i> for several bodies)")->required();
  pose->callback([pose_args] { run_pose(*pose_args); });

  auto standin_out = std::make_shared<std::string>();
  CLI::App* standin = cmd->add_subcommand("standin", "write the generated stand-in body model (no SMPL-X licence needed)");
  standin->add_option("--out", *standin_out, "npz to write")->required();
  standin->callback([standin_out] { body::write_standin_model(*standin_out); });
}
