#include "genzi/pipeline/run_report.h"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "genzi/core/atomic_file.h"
#include "genzi/pipeline/ranking.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<exporting::ReportCurve> loss_curves(const fs::path& trace_file) {
  if (!fs::exists(trace_file)) return {};
  const json trace = json::parse(read_file(trace_file));
  std::map<std::string, exporting::ReportCurve> by_name;
  exporting::ReportCurve total{.name = "total", .steps = {}, .values = {}};
  for (const json& entry : trace.at("entries")) {
    const double step = entry.at("step").get<double>();
    total.steps.push_back(step);
    total.values.push_back(entry.at("total").is_number() ? entry.at("total").get<double>() : std::nan(""));
    for (const auto& [name, term] : entry.at("terms").items()) {
      exporting::ReportCurve& curve = by_name[name];
      curve.name = name;
      curve.steps.push_back(step);
      const json& value = term.at("value");
      const bool on = value.is_number() && term.at("weight").is_number() && term.at("weight").get<double>() != 0;
      curve.values.push_back(on ? value.get<double>() : std::nan(""));
    }
  }
  std::vector<exporting::ReportCurve> out{total};
  for (auto& [name, curve] : by_name) {
    const bool any = std::any_of(curve.values.begin(), curve.values.end(), [](double v) { return std::isfinite(v); });
    if (any) out.push_back(std::move(curve));
  }
  return out;
}

exporting::ReportFit report_fit(const json& s, const views::ViewSet& views, const fs::path& run_dir) {
  const std::string dir = s.at("dir").get<std::string>();
  exporting::ReportFit fit;
  fit.title = fmt::format("{} (stage {}, hypothesis {})", dir, s.at("stage").get<int>(), s.at("hypothesis").get<int>());
  fit.status = s.value("status", "");
  fit.message = s.value("message", "");
  if (fit.message.empty()) fit.message = s.value("note", "");
  for (const views::View& view : views.views) {
    const std::string image = fmt::format("{}/view_{:03d}.png", dir, view.id);
    if (fs::exists(run_dir / image)) fit.images.push_back(image);
    const std::string overlay = fmt::format("{}/overlay_view{:03d}.png", dir, view.id);
    if (fs::exists(run_dir / overlay)) fit.overlays.push_back(overlay);
  }
  if (s.contains("views")) fit.view_ids = s.at("views").get<std::vector<int>>();
  if (s.contains("view_weights")) fit.view_weights = s.at("view_weights").get<std::vector<double>>();
  fit.curves = loss_curves(run_dir / dir / "loss_trace.json");
  if (s.contains("metrics")) fit.rank_score = s.at("metrics").at("rank_score").get<double>();
  return fit;
}

std::string number(const json& value, int digits = 4) {
  return value.is_number() ? fmt::format("{:.{}f}", value.get<double>(), digits) : value.dump();
}

}  // namespace

exporting::ReportData report_data(const RunContext& c, const RunRecord& record, const std::vector<json>& stage0,
                                  const std::vector<json>& stage1, const json& results, const fs::path& run_dir) {
  const json& run = record.data();
  exporting::ReportData data;
  data.title = c.request->prompt;
  data.mode = c.source->mode();
  data.mode_note = run.at("source").value("note", "");
  const Eigen::Vector3d& p = c.request->point_file;
  data.facts = {
      {"scene", c.request->scene},
      {"scene units and up axis", fmt::format("{} ({}); up {} ({})", c.scene->normalization.unit, c.scene->normalization.unit_reason,
                                              c.scene->normalization.up, c.scene->normalization.up_reason)},
      {"interaction point (file coordinates)", fmt::format("{:.3f}, {:.3f}, {:.3f}", p.x(), p.y(), p.z())},
      {"body model", c.body_description},
      {"pose space", c.vposer ? "VPoser (" + c.request->vposer_file + ")" : "axis-angle (no VPoser given)"},
      {"seed", std::to_string(c.config.integer("seed"))},
      {"ranking", run.at("ranking").value("method", "") + ": " + run.at("ranking").value("formula", "")},
      {"views", std::to_string(c.views.views.size())},
      {"genzi version", GENZI_VERSION},
  };
  const json& source = run.at("source");
  if (source.contains("template")) {
    data.facts.push_back({"template", source.value("template", "") + ": " + source.value("description", "")});
    data.facts.push_back({"template chosen because", source.value("reason", "")});
  }
  const json models = run.value("models", json::object());  // a copy: items() must not outlive what it iterates
  for (const auto& [role, model] : models.items()) {
    const bool plain = model.contains("folder") && model.contains("kind");
    data.facts.push_back({role + " model", plain ? fmt::format("{} ({}, {} on {})", model.value("folder", ""), model.value("kind", ""),
                                                               model.value("dtype", ""), model.value("device", ""))
                                                 : model.dump()});
    if (model.contains("fit_targets_without_keypoint"))
      data.facts.push_back({role + " model's layout lacks",
                            fmt::format("{} (fitted without those targets)",
                                        fmt::join(model.at("fit_targets_without_keypoint").get<std::vector<std::string>>(), ", "))});
  }
  if (run.contains("clip")) {
    for (const char* stage : {"stage0", "stage1"}) {
      const json& a = run.at("clip").at(stage);
      if (a.value("fits", 0) == 0) continue;
      data.facts.push_back({fmt::format("CLIP, stage {}", stage[5]),
                            fmt::format("mean of all {:.4f}, mean of max {:.4f} over {} fits (\"{}\")",
                                        a.at("mean_of_all").get<double>(), a.at("mean_of_max").get<double>(),
                                        a.at("fits").get<int>(), run.at("clip").value("prompt", ""))});
    }
  }
  for (const json& note : run.value("config_notes", json::array())) data.facts.push_back({"lighter config", note.get<std::string>()});
  for (const views::View& view : c.views.views) data.view_images.push_back(fmt::format("views/view_{:03d}.png", view.id));
  for (const json& s : stage0) data.stage0.push_back(report_fit(s, c.views, run_dir));
  for (const json& s : stage1) data.stage1.push_back(report_fit(s, c.views, run_dir));
  for (const json& r : results) {
    exporting::ReportResult result;
    result.rank = r.at("rank").get<int>();
    result.source = r.at("source").get<std::string>();
    result.renders = r.at("renders").get<std::vector<std::string>>();
    const json& m = r.at("metrics");
    result.metrics = {{"rank score", number(m.at("rank_score"))}, {"non-collision", number(m.at("non_collision"))},
                      {"contact", number(m.at("contact"), 0)}, {"deepest penetration (m)", number(m.at("min_psi"))},
                      {"2D fit error (of image size)", number(m.at("fit_error_2d"))}};
    if (m.contains("clip_score")) result.metrics.push_back({"CLIP score", number(m.at("clip_score"))});
    for (const auto& [label, path] : r.at("files").items()) result.files.push_back({label, path.get<std::string>()});
    data.results.push_back(std::move(result));
  }
  for (const json& f : run.value("failures", json::array())) {
    data.warnings.push_back(fmt::format("{}: {} ({})", f.value("dir", ""), f.value("status", ""), f.value("reason", "")));
  }
  if (results.empty()) data.warnings.push_back("no result: every hypothesis failed");
  return data;
}

}  // namespace genzi::pipeline
