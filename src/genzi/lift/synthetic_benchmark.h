#pragma once
// The lifting ground-truth benchmark (`genzi bench lift`, bench/lift/genzi_lift_synthetic): for every case
// (synthetic_cases.h) the ground truth's fitting joints are projected into the case's views and corrupted
// (synthetic_observations.h), then fitted twice from the reference's initial state, with learned view weights
// and with fixed weights (the "w/o VC" ablation), and scored against the ground truth:
//   MPJPE and PA-MPJPE on the 22 body joints 0..21, the pelvis error, the outlier AUC (clean views positive, the
//   learned view weight as the score), non-collision and contact against the case's SDF, and wall time.
// No diffusion model or pose detector is involved: this isolates the lifting. The fit uses the axis-angle pose
// space (no VPoser weights are available to it) and the config's schedule, SDF and self-penetration terms.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/core/config.h"
#include "genzi/eval/physical.h"
#include "genzi/lift/fit.h"
#include "genzi/lift/synthetic_cases.h"
#include "genzi/lift/synthetic_observations.h"

namespace genzi::lift {

// The targets the benchmark reports against.
inline constexpr double kTargetMpjpeMm = 60.0;
inline constexpr double kTargetAblationRatio = 1.5;  // fixed-weight MPJPE / learned-weight MPJPE
inline constexpr double kTargetOutlierAuc = 0.9;
inline constexpr double kTargetNonCollision = 0.98;

struct BenchmarkOptions {
  std::string body = "standin";           // "standin" | a path to an SMPL-X-layout npz
  std::vector<std::string> case_filters;  // substrings of case names; empty: every case
  std::filesystem::path scenes_dir;       // the third-party scenes (INDEX.md's folder)
  CorruptionOptions corruption;           // its seed is offset per case and draw (case_corruption_seed)
  int draws = 1;                          // independent corruption draws per case, each fitted and scored
  bool fixed_weight_ablation = true;      // also fit with fixed view weights
};

// The corruption seed of a case's draw: base + 1000 * the case's place in the whole case table (not in the
// selection, so a filtered run reproduces the rows of a full one) + 1,000,000 * draw, which keeps the seeds of
// single-draw runs. Seeds alias across bases that differ by a multiple of 1000 (one case's draw is another
// base's case): sweep with --draws, not over `seed`. Throws genzi::Error for a case not in the table.
std::uint64_t case_corruption_seed(std::uint64_t base, const SyntheticCaseSpec& spec, int draw);

struct FitScore {
  double mpjpe_mm = 0, pa_mpjpe_mm = 0, pelvis_mm = 0;
  double non_collision = 0, contact = 0;
  double min_psi = 0;  // the deepest vertex (m, negative inside): how far a fit without contact floats
  double seconds = 0;
  FitTimings timings;
  std::vector<double> view_weights;  // per fitted view
  std::optional<std::string> failure;
  std::string start;  // the fit start's method and detail (fit_setup.h)
};

struct CaseResult {
  std::string name, prompt, pose, unit;
  std::string scene;                  // as the case table names it: a file under the scenes folder, or builtin:room
  int draw = 0;                       // which corruption draw of the case (BenchmarkOptions::draws)
  std::uint64_t seed = 0;             // its corruption seed
  double metres_per_unit = 1;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitX();
  double yaw_from_spec_deg = 0;
  int views = 0;                      // views the selection gave
  int fitted_views = 0;               // views that passed the keypoint acceptance
  std::vector<int> outlier_views;     // view indices (into the selection)
  std::vector<std::string> outlier_kinds;
  std::vector<int> fitted_view_ids;   // the view index of each fitted view, in fit order
  std::optional<double> outlier_auc;  // absent without both clean and outlier fitted views
  eval::PhysicalMetrics truth;  // the ground truth's own contact, non-collision and deepest vertex
  FitScore learned;
  std::optional<FitScore> fixed;
};

struct BenchmarkSummary {
  double mean_mpjpe_mm = 0, mean_pa_mpjpe_mm = 0;
  std::optional<double> mean_mpjpe_mm_fixed_weights, ablation_ratio;
  std::optional<double> mean_outlier_auc;
  // The target's measure is spec 8.3's: each fit's non-collision, then the mean over the pooled fits (as the
  // MPJPE target is read on the mean). The smallest per fit is reported beside it: the reference's -1 cm margin
  // with its no-contact pull lets a seated body with wide contact sink a few per cent of its vertices.
  double mean_non_collision = 0;
  double min_non_collision = 1;
  double mean_contact = 0;        // spec 8.3's contact (0 or 1 per fit) pooled: no target, but the no-contact
                                  // term trades it against accuracy, so it is read beside the others
  bool mpjpe_met = false, ablation_met = false, auc_met = false, non_collision_met = false;
};

struct BenchmarkReport {
  std::string model;  // the body option and what it is
  int64_t model_vertices = 0;
  int draws = 1;  // corruption draws per case; `cases` holds one result per case and draw, keyed by (name, draw)
  std::vector<CaseResult> cases;
  BenchmarkSummary summary;
};

// "standin" (body/standin.h) or an npz path, with lift.num_pca_comps hand components.
body::BodyModel benchmark_body_model(const std::string& body, const Config& config);

// Fits one case's observations with the config's stage-0 options (learned or fixed view weights) and scores it.
FitScore fit_and_score(const SyntheticCase& c, const SyntheticObservations& observations, const body::BodyModel& model,
                       const Config& config, bool learn_view_weights, std::vector<int>* fitted_view_ids = nullptr);

// The means, the smallest non-collision per fit and the targets met (spec 8.3's pooled means), over the fits of
// one run.
BenchmarkSummary summarise_cases(const std::vector<CaseResult>& cases);

BenchmarkReport run_lift_benchmark(const Config& config, const BenchmarkOptions& options);

// The scenes folder when none is given: the repository's data/scenes, where the benchmark's scenes ship.
std::filesystem::path default_scenes_dir();

std::string benchmark_table(const BenchmarkReport& report);  // one line per case and the summary, for terminals
std::string benchmark_json(const BenchmarkReport& report);  // the report as pretty JSON
void write_benchmark_json(const std::filesystem::path& path, const BenchmarkReport& report);  // atomic

}  // namespace genzi::lift
