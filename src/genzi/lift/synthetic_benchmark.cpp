#include "genzi/lift/synthetic_benchmark.h"

#include <torch/types.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/eval/physical.h"
#include "genzi/eval/pose_error.h"
#include "genzi/eval/roc.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/scene/sdf_torch.h"

namespace genzi::lift {

namespace {

using json = nlohmann::json;
constexpr int64_t kScoredJoints = 22;  // pelvis and the 21 body joints

eval::Joints body_joints(const Eigen::Matrix<double, Eigen::Dynamic, 3>& joints) {
  return joints.topRows(kScoredJoints);
}

eval::Joints body_joints(const at::Tensor& joints) {
  const at::Tensor j = joints.slice(0, 0, kScoredJoints).to(torch::kCPU, torch::kFloat64).contiguous();
  const auto a = j.accessor<double, 2>();
  eval::Joints out(kScoredJoints, 3);
  for (int64_t i = 0; i < kScoredJoints; ++i) out.row(i) << a[i][0], a[i][1], a[i][2];
  return out;
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / double(values.size());
}

json timings_json(const FitTimings& t) {
  return {{"total_s", t.total_s},         {"body_s", t.body_s},           {"energies_s", t.energies_s},
          {"self_detect_s", t.self_detect_s}, {"self_energy_s", t.self_energy_s}, {"backward_s", t.backward_s},
          {"step_s", t.step_s}};
}

json optional_json(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

}  // namespace

BenchmarkSummary summarise_cases(const std::vector<CaseResult>& cases) {
  BenchmarkSummary s;
  std::vector<double> learned, pa, fixed, auc, non_collision, contact;
  for (const CaseResult& c : cases) {
    non_collision.push_back(c.learned.non_collision);
    contact.push_back(c.learned.contact);
    learned.push_back(c.learned.mpjpe_mm);
    pa.push_back(c.learned.pa_mpjpe_mm);
    if (c.fixed) fixed.push_back(c.fixed->mpjpe_mm);
    if (c.outlier_auc) auc.push_back(*c.outlier_auc);
    s.min_non_collision = std::min(s.min_non_collision, c.learned.non_collision);
  }
  s.mean_mpjpe_mm = mean(learned);
  s.mean_pa_mpjpe_mm = mean(pa);
  s.mean_non_collision = mean(non_collision);
  s.mean_contact = mean(contact);
  if (!fixed.empty() && fixed.size() == learned.size()) {
    s.mean_mpjpe_mm_fixed_weights = mean(fixed);
    s.ablation_ratio = *s.mean_mpjpe_mm_fixed_weights / std::max(s.mean_mpjpe_mm, 1e-9);
  }
  if (!auc.empty()) s.mean_outlier_auc = mean(auc);
  s.mpjpe_met = !cases.empty() && s.mean_mpjpe_mm <= kTargetMpjpeMm;
  s.ablation_met = s.ablation_ratio && *s.ablation_ratio >= kTargetAblationRatio;
  s.auc_met = s.mean_outlier_auc && *s.mean_outlier_auc >= kTargetOutlierAuc;
  s.non_collision_met = !cases.empty() && s.mean_non_collision >= kTargetNonCollision;
  return s;
}

std::uint64_t case_corruption_seed(std::uint64_t base, const SyntheticCaseSpec& spec, int draw) {
  const std::vector<SyntheticCaseSpec>& table = synthetic_case_specs();
  const auto it = std::find_if(table.begin(), table.end(), [&](const SyntheticCaseSpec& s) { return s.name == spec.name; });
  require(it != table.end(), "the case is not in the benchmark's case table", {.field = "case", .value = spec.name});
  return base + 1000 * std::uint64_t(it - table.begin()) + 1000000 * std::uint64_t(draw);
}

body::BodyModel benchmark_body_model(const std::string& body, const Config& config) {
  body::BodyModelOptions options;
  options.num_pca_comps = config.integer("lift.num_pca_comps");
  if (body == "standin") return body::BodyModel(body::model_data_from_npz(body::make_standin_model(), "standin"), options);
  require(std::filesystem::exists(body), "the benchmark's body model file is missing",
          {.file = body, .field = "--body", .expected = "standin or an SMPL-X npz"});
  return body::BodyModel::load(body, options);
}

FitScore fit_and_score(const SyntheticCase& c, const SyntheticObservations& observations, const body::BodyModel& model,
                       const Config& config, bool learn_view_weights, std::vector<int>* fitted_view_ids) {
  const AcceptanceRule rule{.score_thresh = config.number("keypoints.score_thresh"),
                            .min_joints = config.integer("keypoints.min_joints")};
  FitInput input;
  input.model = &model;
  Eigen::Vector3d mean_eye = Eigen::Vector3d::Zero();
  for (std::size_t v = 0; v < c.views.size(); ++v) {
    mean_eye += c.views[v].camera.eye;
    if (!accept_view(observations.targets[v], rule)) continue;
    input.cameras.push_back(c.views[v].camera);
    input.targets.push_back(observations.targets[v]);
  }
  mean_eye /= double(c.views.size());
  if (fitted_view_ids) {
    fitted_view_ids->clear();
    for (const ViewTargets& t : input.targets) fitted_view_ids->push_back(t.view);
  }
  const scene::SdfTensor sdf(c.sdf, model.data().device());
  input.sdf = &sdf;
  input.interaction_point = c.point_world;
  // As the pipeline starts a fit without a prior (lift.init); the eyes' centroid is that of every selected view.
  const FitStart begin = fit_start(model, config, mean_eye, c.point_world, input.cameras, input.targets,
                                   body::PoseSpace::axis_angle);
  input.init = begin.state;
  log::info(fmt::format("{}: {} start ({})", c.spec.name, begin.method, begin.detail));

  FitOptions options = FitOptions::from_config(config, 0);
  options.learn_view_weights = learn_view_weights;
  const auto start = std::chrono::steady_clock::now();
  const BodyFit fit = fit_body(input, options);
  FitScore score;
  score.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const eval::Joints estimate = body_joints(fit.joints), truth = body_joints(c.truth.body.joints);
  score.mpjpe_mm = 1000 * eval::mpjpe(estimate, truth);
  score.pa_mpjpe_mm = 1000 * eval::pa_mpjpe(estimate, truth);
  score.pelvis_mm = 1000 * eval::root_error(estimate, truth);
  const eval::PhysicalMetrics physical = eval::physical_metrics(c.sdf, vertex_list(fit.vertices));
  score.non_collision = physical.non_collision;
  score.contact = physical.contact;
  score.min_psi = physical.min_psi;
  score.timings = fit.timings;
  score.view_weights = fit.view_weights;
  score.failure = fit.failure;
  score.start = begin.method + ": " + begin.detail;
  return score;
}

namespace {

// "name" in single-draw runs, "name#draw" otherwise: the table's and the progress lines' row label.
std::string run_label(const std::string& name, int draw, int draws) {
  return draws > 1 ? fmt::format("{}#{}", name, draw) : name;
}

// Where one run sits in the benchmark, for the progress lines.
struct RunPlace {
  std::size_t run, runs;
  int draw, draws;
};

// One corruption draw of a case: its observations, the learned-weight fit, and the ablation when asked.
CaseResult run_draw(const SyntheticCase& c, const std::vector<geometry::Camera>& cameras, const RunPlace& place,
                    const body::BodyModel& model, const Config& config, const BenchmarkOptions& options) {
  const SyntheticCaseSpec& spec = c.spec;
  CorruptionOptions corruption = options.corruption;
  corruption.seed = case_corruption_seed(options.corruption.seed, spec, place.draw);
  const SyntheticObservations observations =
      synthesize_observations(cameras, c.truth.body.fit_joints, c.decoy_joints, corruption);

  const std::string label = run_label(spec.name, place.draw, place.draws);
  CaseResult r;
  r.name = spec.name;
  r.draw = place.draw;
  r.seed = corruption.seed;
  r.prompt = spec.prompt;
  r.scene = spec.scene;  // as the case table names it, so results do not hold one machine's paths
  r.pose = spec.pose;
  r.unit = c.unit;
  r.metres_per_unit = c.metres_per_unit;
  r.point_world = c.point_world;
  r.direction_world = c.truth.direction;
  r.yaw_from_spec_deg = c.truth.yaw_from_hint_deg;
  r.views = int(c.views.size());
  r.outlier_views = observations.outlier_views;
  for (int v : observations.outlier_views)
    r.outlier_kinds.emplace_back(outlier_kind_name(observations.outlier_kind[std::size_t(v)]));
  r.truth = c.truth.metrics;

  log::info(fmt::format("[{}/{}] {} (seed {}): fitting {} views ({} outliers), learned view weights", place.run + 1,
                        place.runs, label, r.seed, r.views, r.outlier_views.size()));
  r.learned = fit_and_score(c, observations, model, config, true, &r.fitted_view_ids);
  r.fitted_views = int(r.fitted_view_ids.size());
  std::vector<double> clean, outlier;
  for (std::size_t i = 0; i < r.fitted_view_ids.size(); ++i) {
    const int view = r.fitted_view_ids[i];
    const bool is_outlier = observations.outlier_kind[std::size_t(view)] != OutlierKind::none;
    (is_outlier ? outlier : clean).push_back(r.learned.view_weights[i]);
  }
  if (!clean.empty() && !outlier.empty()) r.outlier_auc = eval::roc_auc(clean, outlier);
  log::info(fmt::format("[{}/{}] {}: MPJPE {:.1f} mm, PA-MPJPE {:.1f} mm, pelvis {:.1f} mm, AUC {}, "
                        "non-collision {:.4f}, {:.1f} s",
                        place.run + 1, place.runs, label, r.learned.mpjpe_mm, r.learned.pa_mpjpe_mm,
                        r.learned.pelvis_mm, r.outlier_auc ? fmt::format("{:.3f}", *r.outlier_auc) : "n/a",
                        r.learned.non_collision, r.learned.seconds));
  if (options.fixed_weight_ablation) {
    r.fixed = fit_and_score(c, observations, model, config, false);
    log::info(fmt::format("[{}/{}] {}: fixed view weights: MPJPE {:.1f} mm, PA-MPJPE {:.1f} mm, {:.1f} s",
                          place.run + 1, place.runs, label, r.fixed->mpjpe_mm, r.fixed->pa_mpjpe_mm,
                          r.fixed->seconds));
  }
  return r;
}

}  // namespace

BenchmarkReport run_lift_benchmark(const Config& config, const BenchmarkOptions& options) {
  require(options.draws >= 1, "the benchmark needs at least one corruption draw per case",
          {.field = "draws", .value = std::to_string(options.draws), .expected = ">= 1"});
  const body::BodyModel model = benchmark_body_model(options.body, config);
  BenchmarkReport report;
  report.model_vertices = model.data().num_vertices();
  report.draws = options.draws;
  report.model = fmt::format("{} ({}, {} vertices, {} faces)", options.body, body::model_kind_name(model.data().kind),
                             model.data().num_vertices(), model.data().num_faces());
  const std::vector<SyntheticCaseSpec> specs = select_case_specs(options.case_filters);
  log::info(fmt::format("lift benchmark: {} cases, body {}", specs.size(), report.model));

  RunPlace place{.run = 0, .runs = specs.size() * std::size_t(options.draws), .draw = 0, .draws = options.draws};
  for (const SyntheticCaseSpec& spec : specs) {
    const SyntheticCase c = build_case(spec, model, config, options.scenes_dir);
    std::vector<geometry::Camera> cameras;
    for (const views::View& view : c.views) cameras.push_back(view.camera);
    for (place.draw = 0; place.draw < options.draws; ++place.draw, ++place.run)
      report.cases.push_back(run_draw(c, cameras, place, model, config, options));
  }
  report.summary = summarise_cases(report.cases);
  return report;
}

std::filesystem::path default_scenes_dir() { return GENZI_SHIPPED_SCENES_DIR; }

std::string benchmark_table(const BenchmarkReport& report) {
  std::string text = fmt::format("model: {}\n{:<22} {:>5} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>7} {:>7}\n", report.model,
                                 "case", "views", "MPJPE", "PA", "pelvis", "fixed", "AUC", "noncol", "s", "s_fix");
  for (const CaseResult& c : report.cases) {
    text += fmt::format("{:<22} {:>5} {:>8.1f} {:>8.1f} {:>8.1f} {:>8} {:>6} {:>7.4f} {:>7.1f} {:>7}\n",
                        run_label(c.name, c.draw, report.draws),
                        c.fitted_views, c.learned.mpjpe_mm, c.learned.pa_mpjpe_mm, c.learned.pelvis_mm,
                        c.fixed ? fmt::format("{:.1f}", c.fixed->mpjpe_mm) : "-",
                        c.outlier_auc ? fmt::format("{:.3f}", *c.outlier_auc) : "n/a", c.learned.non_collision,
                        c.learned.seconds, c.fixed ? fmt::format("{:.1f}", c.fixed->seconds) : "-");
  }
  const BenchmarkSummary& s = report.summary;
  auto met = [](bool ok) { return ok ? "met" : "NOT met"; };
  text += fmt::format("mean MPJPE {:.1f} mm (target <= {}: {}), PA-MPJPE {:.1f} mm\n", s.mean_mpjpe_mm, kTargetMpjpeMm,
                      met(s.mpjpe_met), s.mean_pa_mpjpe_mm);
  if (s.ablation_ratio)
    text += fmt::format("fixed view weights: mean MPJPE {:.1f} mm, {:.2f}x (target >= {}: {})\n",
                        *s.mean_mpjpe_mm_fixed_weights, *s.ablation_ratio, kTargetAblationRatio, met(s.ablation_met));
  text += fmt::format("mean outlier AUC {} (target >= {}: {}); mean non-collision {:.4f} (target >= {}: {}), "
                      "smallest per fit {:.4f}; contact {:.3f} of the fits\n",
                      s.mean_outlier_auc ? fmt::format("{:.3f}", *s.mean_outlier_auc) : "n/a", kTargetOutlierAuc,
                      met(s.auc_met), s.mean_non_collision, kTargetNonCollision, met(s.non_collision_met),
                      s.min_non_collision, s.mean_contact);
  return text;
}

std::string benchmark_json(const BenchmarkReport& report) {
  json cases = json::array();
  for (const CaseResult& c : report.cases) {
    json entry = {{"name", c.name},
                  {"draw", c.draw},
                  {"seed", c.seed},
                  {"prompt", c.prompt},
                  {"scene", c.scene},
                  {"scene_unit", c.unit},
                  {"metres_per_unit", c.metres_per_unit},
                  {"point_world", {c.point_world.x(), c.point_world.y(), c.point_world.z()}},
                  {"direction_world", {c.direction_world.x(), c.direction_world.y(), c.direction_world.z()}},
                  {"yaw_from_spec_deg", c.yaw_from_spec_deg},
                  {"body", c.pose},
                  {"views", c.views},
                  {"fitted_views", c.fitted_views},
                  {"outlier_views", c.outlier_views},
                  {"outlier_kinds", c.outlier_kinds},
                  {"truth_min_psi", c.truth.min_psi},
                  {"truth_non_collision", c.truth.non_collision},
                  {"truth_contact", c.truth.contact},
                  {"mpjpe_mm", c.learned.mpjpe_mm},
                  {"pa_mpjpe_mm", c.learned.pa_mpjpe_mm},
                  {"pelvis_mm", c.learned.pelvis_mm},
                  {"outlier_auc", optional_json(c.outlier_auc)},
                  {"view_weights", c.learned.view_weights},
                  {"fitted_view_ids", c.fitted_view_ids},
                  {"non_collision", c.learned.non_collision},
                  {"contact", c.learned.contact},
                  {"min_psi", c.learned.min_psi},
                  {"seconds", c.learned.seconds},
                  {"timings", timings_json(c.learned.timings)},
                  {"start", c.learned.start},
                  {"failure", c.learned.failure ? json(*c.learned.failure) : json(nullptr)}};
    entry["mpjpe_mm_fixed_weights"] = c.fixed ? json(c.fixed->mpjpe_mm) : json(nullptr);
    entry["pa_mpjpe_mm_fixed_weights"] = c.fixed ? json(c.fixed->pa_mpjpe_mm) : json(nullptr);
    entry["non_collision_fixed_weights"] = c.fixed ? json(c.fixed->non_collision) : json(nullptr);
    entry["seconds_fixed_weights"] = c.fixed ? json(c.fixed->seconds) : json(nullptr);
    cases.push_back(std::move(entry));
  }
  const BenchmarkSummary& s = report.summary;
  std::vector<std::string> names;
  for (const CaseResult& c : report.cases)
    if (std::find(names.begin(), names.end(), c.name) == names.end()) names.push_back(c.name);
  json summary = {{"cases", names.size()},
                  {"fits", report.cases.size()},
                  {"mean_mpjpe_mm", s.mean_mpjpe_mm},
                  {"mean_pa_mpjpe_mm", s.mean_pa_mpjpe_mm},
                  {"mean_mpjpe_mm_fixed_weights", optional_json(s.mean_mpjpe_mm_fixed_weights)},
                  {"ablation_ratio", optional_json(s.ablation_ratio)},
                  {"mean_outlier_auc", optional_json(s.mean_outlier_auc)},
                  {"draws", report.draws},
                  {"mean_non_collision", s.mean_non_collision},
                  {"min_non_collision", s.min_non_collision},
                  {"mean_contact", s.mean_contact},
                  {"targets",
                   {{"mpjpe_mm_max", kTargetMpjpeMm},
                    {"ablation_ratio_min", kTargetAblationRatio},
                    {"outlier_auc_min", kTargetOutlierAuc},
                    {"mean_non_collision_min", kTargetNonCollision}}},
                  {"targets_met",
                   {{"mpjpe", s.mpjpe_met},
                    {"ablation", s.ablation_met},
                    {"outlier_auc", s.auc_met},
                    {"non_collision", s.non_collision_met}}}};
  return json{{"model", report.model}, {"model_vertices", report.model_vertices}, {"cases", cases}, {"summary", summary}}
             .dump(2) + "\n";
}

void write_benchmark_json(const std::filesystem::path& path, const BenchmarkReport& report) {
  write_file_atomically(path, benchmark_json(report));
}

}  // namespace genzi::lift
