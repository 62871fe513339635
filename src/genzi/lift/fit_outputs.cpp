#include "genzi/lift/fit_outputs.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include "genzi/body/export.h"
#include "genzi/body/vposer.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/lift/terms.h"

namespace genzi::lift {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

void write_json(const fs::path& path, const json& root) { write_file_atomically(path, root.dump(1) + "\n"); }

json parse_json(const fs::path& path) {
  const std::string bytes = read_file(path);
  try {
    return json::parse(bytes);
  } catch (const json::exception& e) {  // parse errors, and numbers beyond double's range
    throw Error("not valid JSON", {.file = path.string(), .value = e.what()});
  }
}

std::vector<double> numbers(const json& root, const std::string& key, const fs::path& path) {
  require(root.is_object() && root.contains(key), "missing field", {.file = path.string(), .field = key, .expected = "the field to be present"});
  const json& list = root.at(key);
  require(list.is_array(), "not a list", {.file = path.string(), .field = key, .expected = "a list of numbers"});
  std::vector<double> values;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = key + "[" + std::to_string(i) + "]";
    require(list[i].is_number(), "not a number", {.file = path.string(), .field = field, .value = list[i].dump(), .expected = "a number"});
    values.push_back(list[i].get<double>());
    require(std::isfinite(values.back()), "not a finite number",
            {.file = path.string(), .field = field, .value = list[i].dump(), .expected = "a finite number"});
  }
  return values;
}

void require_length(const std::vector<double>& values, std::size_t length, const std::string& key, const fs::path& path,
                    const std::string& why) {
  require(values.size() == length, "wrong length",
          {.file = path.string(), .field = key, .value = std::to_string(values.size()) + " numbers",
           .expected = std::to_string(length) + " " + why});
}

// The Gram-Schmidt decoding of the 6D form needs a nonzero first column and a second one not parallel to it.
bool orientation_is_degenerate(const std::array<double, 6>& r6) {
  const Eigen::Vector3d a1(r6[0], r6[2], r6[4]);
  const Eigen::Vector3d a2(r6[1], r6[3], r6[5]);
  return a1.norm() < 1e-8 || a1.cross(a2).norm() < 1e-8 * a1.norm() * std::max(a2.norm(), 1e-300);
}

}  // namespace

void write_fit_state_json(const fs::path& path, const FitState& state) {
  const json root = {{"transl", {state.transl.x(), state.transl.y(), state.transl.z()}},
                     {"global_orient_6d", state.global_orient_6d},
                     {"pose_space", std::string(body::pose_space_name(state.pose_space))},
                     {"pose", state.pose},
                     {"betas", state.betas}};
  write_json(path, root);
}

FitState read_fit_state_json(const fs::path& path) {
  const json root = parse_json(path);
  FitState state;
  const std::vector<double> transl = numbers(root, "transl", path);
  require_length(transl, 3, "transl", path, "(x, y, z)");
  state.transl = Eigen::Vector3d(transl[0], transl[1], transl[2]);
  const std::vector<double> r6 = numbers(root, "global_orient_6d", path);
  require_length(r6, 6, "global_orient_6d", path, "(R00, R01, R10, R11, R20, R21)");
  std::copy(r6.begin(), r6.end(), state.global_orient_6d.begin());
  require(!orientation_is_degenerate(state.global_orient_6d), "degenerate 6D orientation",
          {.file = path.string(), .field = "global_orient_6d", .expected = "two non-parallel, nonzero columns"});

  require(root.contains("pose_space") && root.at("pose_space").is_string(), "missing or non-text field",
          {.file = path.string(), .field = "pose_space", .expected = "\"vposer\" or \"axis_angle\""});
  try {
    state.pose_space = body::parse_pose_space(root.at("pose_space").get<std::string>());
  } catch (const Error& e) {
    throw e.with_field("pose_space").with_file(path.string());
  }
  state.pose = numbers(root, "pose", path);
  const bool latent = state.pose_space == body::PoseSpace::vposer;
  require_length(state.pose, std::size_t(latent ? body::kVposerLatentDim : body::kVposerPoseDim), "pose", path,
                 latent ? "(the VPoser latent)" : "(21 axis-angle rotations)");
  state.betas = numbers(root, "betas", path);
  return state;
}

void write_view_weights_json(const fs::path& path, const std::vector<int>& view_ids, const std::vector<double>& weights,
                             bool fixed) {
  require(view_ids.size() == weights.size(), "one weight per view is needed",
          {.file = path.string(), .field = "views", .value = std::to_string(weights.size()) + " weights",
           .expected = std::to_string(view_ids.size())});
  json views = json::array();
  for (std::size_t i = 0; i < view_ids.size(); ++i) views.push_back({{"view", view_ids[i]}, {"weight", finite_or_null(weights[i])}});
  write_json(path, {{"views", views}, {"fixed", fixed}});
}

void write_loss_trace_json(const fs::path& path, const std::vector<int>& view_ids, const std::vector<TraceEntry>& trace) {
  json entries = json::array();
  for (const TraceEntry& entry : trace) {
    json terms = json::object();
    for (std::size_t t = 0; t < kNumTerms; ++t) {
      terms[std::string(term_name(kAllTerms[t]))] = {{"value", finite_or_null(entry.value[t])},
                                                      {"weight", finite_or_null(entry.weight[t])}};
    }
    json weights = json::array();
    for (double w : entry.view_weights) weights.push_back(finite_or_null(w));
    entries.push_back({{"step", entry.step},
                       {"total", finite_or_null(entry.total)},
                       {"terms", terms},
                       {"view_weights", weights},
                       {"self_collisions", entry.self_collisions}});
  }
  write_json(path, {{"views", view_ids}, {"entries", entries}});
}

void write_fit_json(const fs::path& path, const BodyFit& fit, const FitRunInfo& info) {
  const FitTimings& t = fit.timings;
  const json timings = {{"total_s", t.total_s},         {"body_s", t.body_s},
                        {"energies_s", t.energies_s},   {"self_detect_s", t.self_detect_s},
                        {"self_energy_s", t.self_energy_s}, {"backward_s", t.backward_s},
                        {"step_s", t.step_s}};
  const json root = {{"hypothesis", info.hypothesis},
                     {"stage", info.stage},
                     {"steps_done", fit.steps_done},
                     {"skipped_steps", fit.skipped_steps},
                     {"failure", fit.failure ? json(*fit.failure) : json(nullptr)},
                     {"timings", timings},
                     {"pose_space", std::string(body::pose_space_name(fit.state.pose_space))},
                     {"body_model", info.body_model}};
  write_json(path, root);
}

void write_fit_outputs(const fs::path& dir, const body::BodyModel& model, const BodyFit& fit, const FitRunInfo& info) {
  fs::create_directories(dir);
  const body::SmplxParams params = body::export_params(model, fit.params);
  body::write_params_npz(dir / "smplx.npz", params);
  body::write_params_json(dir / "smplx.json", params);
  body::write_blender_animation_npz(dir / "smplx_blender.npz", params);
  body::write_mesh(dir / "human.obj", fit.vertices, model.faces());
  body::write_mesh(dir / "human.ply", fit.vertices, model.faces());
  write_fit_state_json(dir / "params_state.json", fit.state);
  write_view_weights_json(dir / "view_weights.json", fit.view_ids, fit.view_weights, info.fixed_view_weights);
  write_loss_trace_json(dir / "loss_trace.json", fit.view_ids, fit.trace);
  write_fit_json(dir / "fit.json", fit, info);
}

}  // namespace genzi::lift
