#pragma once
// results/rank_NN/: the ranked final fits, each with everything a user takes away:
//   smplx.npz, smplx.json, smplx_blender.npz, params_state.json   (copied from the fit's folder)
//   human.obj, human.ply                                           (copied)
//   scene_with_human.glb                                           (export/scene_glb.h)
//   render_NNN.png                                                 the result composited into view NNN
//   metrics.json   {"rank", "source", "ranking", "rank_score", "non_collision", "contact", "min_psi",
//                   "fit_error_2d", "pelvis_world": [x, y, z] (the pelvis joint, world frame),
//                   "view_weights": [{"view", "weight"}]}

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "genzi/pipeline/run_context.h"

namespace genzi::pipeline {

// `ranked`: hypothesis summaries (hypothesis_fit.h) of fitted hypotheses, best first. Writes rank_00, rank_01, ...
// under run_dir/results (each folder is built under a temporary name and renamed when whole). Returns one
// entry per result: {"rank", "dir", "source", "renders": [...], "files": {...}, "metrics": {...}}.
nlohmann::json write_results(const RunContext& c, const std::vector<nlohmann::json>& ranked,
                             const std::filesystem::path& run_dir);

}  // namespace genzi::pipeline
