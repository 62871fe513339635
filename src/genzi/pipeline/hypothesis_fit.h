#pragma once
// One hypothesis of one stage, as a step of the run: its imagined views, masks and keypoints written to its
// folder, its accepted views chosen, the fit run (stage 0 from the reference's start, stage 1 from the prior),
// the fit's files, overlays and metrics written, and a summary returned (stored in run.json for resume).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "genzi/imagine/hypothesis.h"
#include "genzi/lift/fit.h"
#include "genzi/pipeline/run_context.h"

namespace genzi::pipeline {

// What a finished hypothesis step leaves (also its run.json detail):
// {"dir", "stage", "hypothesis", "prior": dir | null, "status": "fitted" | "skipped" | "failed", "message",
//  "views": [ids], "dropped_views": [ids], "view_weights": [w], "note",
//  "metrics": {"non_collision", "contact", "min_psi", "fit_error_2d", "rank_score"} (fitted only)}
struct HypothesisOutcome {
  nlohmann::json summary;
  bool fitted() const { return summary.value("status", "") == "fitted"; }
};

struct PriorFit {
  std::string dir;            // relative to the run folder
  lift::FitState state;
};

// "stage000_hyp001", or "<prior>_stage001_hyp000" for a refinement.
std::string hypothesis_dir_name(int stage, int index, const std::string& prior_dir);

HypothesisOutcome fit_hypothesis(const RunContext& c, const imagine::Hypothesis& hypothesis, int stage,
                                 const std::optional<PriorFit>& prior, const std::filesystem::path& run_dir);

// The fitted state a finished hypothesis left in its folder (params_state.json).
lift::FitState read_hypothesis_state(const std::filesystem::path& run_dir, const nlohmann::json& summary);

}  // namespace genzi::pipeline
