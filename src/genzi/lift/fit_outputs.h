#pragma once
// What one fit leaves in its folder (genzi's counterpart of reference-spec §1.4), every file written atomically:
//   smplx.npz, smplx.json    the final body parameters in the file convention of body/export.h
//   smplx_blender.npz        the same pose for the SMPL-X Blender add-on
//   human.obj, human.ply     the final mesh
//   params_state.json        the optimised parameters themselves (FitState), to resume or refine from:
//                            {"transl": [3], "global_orient_6d": [6], "pose_space": "vposer" | "axis_angle",
//                             "pose": [32 | 63], "betas": [num_betas]}
//   view_weights.json        {"views": [{"view": id, "weight": w}, ...], "fixed": bool}
//   loss_trace.json          {"views": [ids], "entries": [{"step", "total", "terms": {name: {"value", "weight"}},
//                             "view_weights": [w per view], "self_collisions"}, ...]}; a NaN (a term not evaluated
//                             at that step) is written as null
//   fit.json                 {"hypothesis", "stage", "steps_done", "skipped_steps", "failure": text | null,
//                             "timings": {"total_s", "body_s", ...}, "pose_space", "body_model"}
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/lift/fit.h"

namespace genzi::lift {

// What the run knows about a fit that BodyFit does not hold.
struct FitRunInfo {
  int hypothesis = 0;
  int stage = 0;
  std::string body_model;  // the model file, or a note that the generated stand-in was used
  bool fixed_view_weights = false;
};

void write_fit_state_json(const std::filesystem::path& path, const FitState& state);
// Throws genzi::Error naming the file and field for missing or non-finite values, a pose of the wrong length
// for its space, or a degenerate 6D orientation (columns zero or parallel).
FitState read_fit_state_json(const std::filesystem::path& path);

void write_view_weights_json(const std::filesystem::path& path, const std::vector<int>& view_ids,
                             const std::vector<double>& weights, bool fixed);
void write_loss_trace_json(const std::filesystem::path& path, const std::vector<int>& view_ids,
                           const std::vector<TraceEntry>& trace);
void write_fit_json(const std::filesystem::path& path, const BodyFit& fit, const FitRunInfo& info);

// Every file listed above into `dir` (created if needed). `model` is the one the fit ran.
void write_fit_outputs(const std::filesystem::path& dir, const body::BodyModel& model, const BodyFit& fit,
                       const FitRunInfo& info);

}  // namespace genzi::lift
