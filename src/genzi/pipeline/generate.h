#pragma once
// genzi generate: the reference's per-prompt pipeline (reference-spec §1.2, §1.3) in one run folder.
//
//   views      select the cameras around the point and render the scene in each (views/)
//   stage 0    the hypothesis source makes N0 hypotheses (K views each); each is fitted on its accepted views
//              from the reference's start (stage000_hyp00k/)
//   rank 0     the fits are ranked (ranking.h); the best int(keep_fraction * N) become the priors
//   stage 1    per prior: its silhouette in every view, dilated, is the mask; the source makes N1 hypotheses;
//              each is fitted from the prior's state with the stage-1 weights (stage000_hyp00k_stage001_hyp00j/)
//   results    every fitted stage-1 hypothesis (or, when none was refined, the stage-0 fits), ranked, into
//              results/rank_NN/
//   report     report.html
//
// Failure handling is the reference's: views with too few accepted keypoints are dropped; a hypothesis with no
// accepted view is skipped and recorded; a run whose every hypothesis fails ends with status "no_results" and a
// clear message (generate returns it; the CLI exits non-zero), never a crash.
//
// Resume (run_record.h): every step is marked complete in run.json only after its outputs are whole; running
// the same request into the same folder again skips them. A folder holding a run of a different request or config
// is refused unless `force` is set, which clears it first.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "genzi/core/config.h"

namespace genzi::pipeline {

inline constexpr const char* kBuiltinRoom = "builtin:room";

// Real mode's models (genzi generate --sd DIR --pose PATH [--clip DIR]); no sd_dir: template mode.
struct ModelSelection {
  std::string sd_dir;    // diffusers StableDiffusionInpaintPipeline folder
  std::string pose_dir;  // ViTPose folder or top-down ONNX file (pose2d/estimator_loader.h)
  std::string clip_dir;  // CLIPModel folder with its tokenizer; ranks the stage-0 fits (spec §8.1)
  std::string dtype = "fp32";  // fp32 | bf16 (CPU) | fp16 (CUDA)
  std::string device = "cpu";
  std::string variant;   // weight file variant of the SD folder ("fp16")
  bool real() const { return !sd_dir.empty(); }
};

struct GenerateRequest {
  std::string scene;               // a scene file, or kBuiltinRoom
  std::string prompt;
  Eigen::Vector3d point_file = Eigen::Vector3d::Zero();  // the scene file's coordinates and units
  std::filesystem::path out_dir;
  std::string body_file;           // SMPL-X npz; empty: the generated stand-in
  std::string vposer_file;         // empty: axis-angle pose
  Config config = Config::defaults();  // resolved
  std::vector<std::string> config_notes;  // what a named lighter config changed, for the report (demo)
  ModelSelection models;
  bool force = false;
};

struct GenerateSummary {
  std::string status;              // "complete" | "no_results"
  std::string message;
  std::filesystem::path report;    // report.html
  int results = 0;
  double seconds = 0;
};

// Throws genzi::Error for bad input (missing scene, point outside the scene, a refused folder, malformed
// weights) before any output that looks complete exists.
GenerateSummary generate(const GenerateRequest& request);

}  // namespace genzi::pipeline
