#include "genzi/pipeline/generate.h"

#include <torch/types.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <fmt/format.h>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/export/report_html.h"
#include "genzi/imagine/inpaint_masks.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/pipeline/hypothesis_fit.h"
#include "genzi/pipeline/ranking.h"
#include "genzi/pipeline/results.h"
#include "genzi/pipeline/run_context.h"
#include "genzi/pipeline/run_record.h"
#include "genzi/pipeline/run_report.h"
#include "genzi/render/silhouette.h"
#include "genzi/views/views_json.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string view_file(int id) { return fmt::format("views/view_{:03d}.png", id); }

void views_step(RunContext& c, RunRecord& record, const fs::path& dir) {
  if (record.is_complete("views")) {
    for (const views::View& view : c.views.views) c.view_images.push_back(read_image(dir / view_file(view.id)));
    return;
  }
  record.begin("views");
  views::write_views_json(dir / "views" / "views.json", c.views);
  for (const views::View& view : c.views.views) {
    c.view_images.push_back(c.renderer->render(view.camera, c.render).rgb);
    write_image(dir / view_file(view.id), c.view_images.back());
  }
  record.complete("views", {{"count", c.views.views.size()}});
}

// The reference's stage-1 masks (spec §4.2): the prior's silhouette, dilated with a ones kernel.
std::vector<Image8> prior_masks(const RunContext& c, const scene::RayIndex& body) {
  const int size = c.config.integer("generate.dilate_size");
  const int iterations = c.config.integer("generate.dilate_iterations");
  std::vector<Image8> masks;
  for (const views::View& view : c.views.views) {
    masks.push_back(imagine::dilate_silhouette(
        render::render_silhouette(view.camera, body, nullptr, c.render.samples_per_pixel), size, iterations));
  }
  return masks;
}

// Real mode follows the reference (spec §4.7): every (stage, prior) call seeds its generator with the same `seed`,
// so candidates differ by their place in the stream and by their conditioning. Template mode mixes in the stage
// and the prior, so its refinements draw fresh corruption.
std::uint64_t hypothesis_seed(const RunContext& c, int stage, int prior) {
  const auto seed = std::uint64_t(c.config.integer("seed"));
  if (c.source->mode() == "diffusion") return seed;
  return seed * 1000003ull + std::uint64_t(stage) * 1000ull + std::uint64_t(prior + 1);
}

struct PriorInputs {
  std::vector<Image8> masks;
  std::vector<Eigen::Vector3f> vertices;
};

// Fits the hypotheses of one stage (one prior in stage 1), each a resumable step; returns their summaries in
// processing order.
std::vector<json> stage_step(RunContext& c, RunRecord& record, const fs::path& dir, int stage, int count,
                             const std::optional<PriorFit>& prior, int prior_index) {
  std::vector<std::string> names;
  bool all_done = true;
  for (int k = 0; k < count; ++k) {
    names.push_back(hypothesis_dir_name(stage, k, prior ? prior->dir : ""));
    all_done = all_done && record.is_complete(names.back());
  }
  std::vector<json> summaries;
  if (all_done) {
    for (const std::string& name : names) summaries.push_back(record.step_detail(name));
    return summaries;
  }

  PriorInputs prior_inputs;
  imagine::ImagineRequest request{.scene = c.scene.get(), .index = c.index.get(), .sdf = &c.sdf_grid, .views = &c.views,
                                  .view_images = &c.view_images, .prompt = c.request->prompt, .stage = stage,
                                  .count = count, .prior_masks = nullptr, .prior_vertices = nullptr,
                                  .prior_index = prior_index, .seed = hypothesis_seed(c, stage, prior_index)};
  if (prior) {
    const body::BodyOutput body = lift::state_body(*c.model, c.vposer_ptr(), prior->state);
    const scene::TriangleMesh mesh = lift::body_triangle_mesh(body.vertices[0], *c.model);
    const scene::RayIndex body_index(mesh);
    prior_inputs.masks = prior_masks(c, body_index);
    prior_inputs.vertices = mesh.positions;
    for (std::size_t v = 0; v < c.views.views.size(); ++v) {
      write_image(dir / fmt::format("masks_{}_stage{:03d}", prior->dir, stage) / fmt::format("mask_{:03d}.png", c.views.views[v].id),
                  prior_inputs.masks[v]);
    }
    request.prior_masks = &prior_inputs.masks;
    request.prior_vertices = &prior_inputs.vertices;
  }
  log::info(fmt::format("stage {}{}: imagining {} hypotheses ({} mode)", stage, prior ? " of " + prior->dir : "", count,
                        c.source->mode()));
  const std::vector<imagine::Hypothesis> hypotheses = c.source->imagine(request);
  require(int(hypotheses.size()) == count, "the hypothesis source returned the wrong number of hypotheses",
          {.field = "generate.inpaints_per_view", .value = std::to_string(hypotheses.size()), .expected = std::to_string(count)});

  for (int k = 0; k < count; ++k) {
    if (record.is_complete(names[std::size_t(k)])) {
      summaries.push_back(record.step_detail(names[std::size_t(k)]));
      continue;
    }
    log::info(fmt::format("stage {}: hypothesis {} of {}", stage, k + 1, count));
    record.begin(names[std::size_t(k)]);
    const HypothesisOutcome outcome = fit_hypothesis(c, hypotheses[std::size_t(k)], stage, prior, dir);
    record.complete(names[std::size_t(k)], outcome.summary);
    summaries.push_back(outcome.summary);
  }
  return summaries;
}

bool fitted(const json& summary) { return summary.value("status", "") == "fitted"; }

std::vector<json> ranked_fits(const std::vector<json>& summaries) {
  std::vector<json> out;
  for (const json& s : summaries)
    if (fitted(s)) out.push_back(s);
  std::stable_sort(out.begin(), out.end(), [](const json& a, const json& b) {
    return a["metrics"]["rank_score"].get<double>() > b["metrics"]["rank_score"].get<double>();
  });
  return out;
}

void write_ranks_csv(const fs::path& path, const std::vector<json>& summaries) {
  std::string text;
  for (const json& s : summaries) {
    if (fitted(s)) text += fmt::format("{},{:.6f}\n", s["dir"].get<std::string>(), s["metrics"]["rank_score"].get<double>());
  }
  write_file_atomically(path, text);
}

json failures_of(const std::vector<json>& summaries) {
  json out = json::array();
  for (const json& s : summaries) {
    if (fitted(s)) continue;
    out.push_back({{"stage", s["stage"]}, {"hypothesis", s["hypothesis"]}, {"dir", s["dir"]}, {"status", s["status"]},
                   {"reason", s["message"]}});
  }
  return out;
}

// The evaluation's CLIP aggregates (spec §8.4) over one stage's fits: MeanOfAll, the mean over every fit, and
// MeanOfMax, the mean over prompts of each prompt's best fit, which for the one prompt of a run is its best.
json clip_aggregates(const std::vector<json>& summaries) {
  std::vector<double> scores;
  for (const json& s : summaries)
    if (fitted(s) && s["metrics"].contains("clip_score")) scores.push_back(s["metrics"]["clip_score"].get<double>());
  if (scores.empty()) return {{"fits", 0}, {"mean_of_all", nullptr}, {"mean_of_max", nullptr}};
  return {{"fits", scores.size()},
          {"mean_of_all", std::accumulate(scores.begin(), scores.end(), 0.0) / double(scores.size())},
          {"mean_of_max", *std::max_element(scores.begin(), scores.end())}};
}

}  // namespace

GenerateSummary generate(const GenerateRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  require(!request.prompt.empty(), "the prompt is empty", {.field = "--prompt", .expected = "a short text, e.g. \"sit on the bench\""});
  const json inputs = run_inputs(request);
  const fs::path dir = request.out_dir;
  // Everything the inputs can be wrong about is found before the folder is touched.
  RunContext c = load_run_context(request);
  RunRecord record = RunRecord::open(dir, digest_text(inputs.dump()), inputs, request.force);
  request.config.write(dir / "config.yaml");
  json& run = record.data();
  run["mode"] = c.source->mode();
  run["source"] = c.source->describe();
  run["body_model"] = c.body_description;
  run["vposer"] = request.vposer_file.empty() ? json(nullptr) : json(request.vposer_file);
  run["seed"] = c.config.integer("seed");
  run["models"] = c.models;
  run["ranking"] = c.clip ? json{{"method", "clip"}, {"prompt", c.clip_prompt},
                                 {"formula", "mean CLIP cosine of the fitted body composited into every view (spec §8.1); "
                                             "the body is rendered in a plain colour, not SMPL-X's texture"}}
                          : json{{"method", kFitRanking}, {"formula", kFitRankingFormula},
                                 {"why", "no CLIP model given (--clip): ranked by the fit and its physical plausibility"}};
  run["config_notes"] = request.config_notes;
  run["scene_normalization"] = {{"unit", c.scene->normalization.unit}, {"unit_reason", c.scene->normalization.unit_reason},
                                {"up", std::string(1, c.scene->normalization.up)}, {"up_reason", c.scene->normalization.up_reason}};
  if (c.source->mode() == "template") {
    log::warn("template mode: no image model is involved; the hypotheses are a posed template (" +
              run["source"].value("template", std::string("?")) + ") projected into the views");
  }
  record.save();

  views_step(c, record, dir);

  const std::vector<double> per_view = c.config.numbers("generate.inpaints_per_view");
  require(per_view.size() == 2 && per_view[0] >= 1 && per_view[1] >= 0, "generate.inpaints_per_view needs two counts",
          {.field = "generate.inpaints_per_view", .expected = "[stage 0 >= 1, stage 1 >= 0]"});
  const double keep_fraction = c.config.number("generate.keep_fraction");
  require(keep_fraction >= 0.0 && keep_fraction <= 1.0, "the kept fraction of stage-0 fits is not a fraction",
          {.field = "generate.keep_fraction", .value = fmt::format("{}", keep_fraction), .expected = "a value in [0, 1]"});
  std::vector<json> stage0 = stage_step(c, record, dir, 0, int(per_view[0]), std::nullopt, -1);
  write_ranks_csv(dir / "stage000_ranks.csv", stage0);
  const std::vector<json> ranked0 = ranked_fits(stage0);
  const auto keep = std::size_t(keep_fraction * double(ranked0.size()));

  std::vector<json> stage1;
  if (per_view[1] >= 1) {
    for (std::size_t p = 0; p < keep; ++p) {
      const PriorFit prior{.dir = ranked0[p]["dir"].get<std::string>(), .state = read_hypothesis_state(dir, ranked0[p])};
      const std::vector<json> refined = stage_step(c, record, dir, 1, int(per_view[1]), prior, ranked0[p]["hypothesis"].get<int>());
      stage1.insert(stage1.end(), refined.begin(), refined.end());
    }
  }
  // Without a refinement (N = 1 keeps no prior, stage 1 is off, or no refinement fitted) the stage-0 fits are
  // the results.
  const std::vector<json> ranked1 = ranked_fits(stage1);
  const bool refined = !ranked1.empty();
  const std::vector<json> final_ranked = refined ? ranked1 : ranked0;

  json failures = failures_of(stage0);
  for (const json& f : failures_of(stage1)) failures.push_back(f);
  run["failures"] = failures;
  run["priors"] = json::array();
  for (std::size_t p = 0; p < keep; ++p) run["priors"].push_back(ranked0[p]["dir"]);
  run["results_from"] = refined ? "stage 1" : "stage 0";
  if (c.clip)
    run["clip"] = {{"prompt", c.clip_prompt}, {"stage0", clip_aggregates(stage0)}, {"stage1", clip_aggregates(stage1)}};

  json results = json::array();
  if (!final_ranked.empty()) {
    if (record.is_complete("results")) {
      results = record.step_detail("results");
    } else {
      record.begin("results");
      results = write_results(c, final_ranked, dir);
      record.complete("results", results);
    }
  }

  GenerateSummary summary;
  summary.results = int(results.size());
  summary.status = final_ranked.empty() ? "no_results" : "complete";
  summary.message = final_ranked.empty()
                        ? fmt::format("every hypothesis failed ({} of {} in stage 0 fitted): no result", ranked0.size(), stage0.size())
                        : fmt::format("{} results, ranked by {}", results.size(), c.clip ? "clip" : kFitRanking);
  record.begin("report");
  summary.report = dir / "report.html";
  exporting::write_report_html(summary.report, report_data(c, record, stage0, stage1, results, dir));
  record.complete("report");

  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run["status"] = summary.status;
  run["message"] = summary.message;
  run["seconds_this_run"] = summary.seconds;
  record.save();
  return summary;
}

}  // namespace genzi::pipeline
