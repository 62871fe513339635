#pragma once
// report.html: one static page per run, written next to the files it shows. It links the run's images by
// relative paths (so the folder can be moved or zipped as a whole), draws the loss curves as inline SVG, and
// loads nothing from the network: no scripts, styles or fonts from outside the file. A small inline script marks
// the page when every image has loaded (`<body data-images="ok">`, or "broken: N" when some did not), which
// the browser test reads.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace genzi::exporting {

struct ReportCurve {
  std::string name;                  // term name or "total"
  std::vector<double> steps, values; // NaN values are gaps
};

struct ReportFit {
  std::string title;                 // e.g. "stage 0, hypothesis 1"
  std::string status;                // "fitted", "skipped", "failed"
  std::string message;               // why skipped or failed, or a note
  std::vector<std::string> images;   // relative to the report: the hypothesis' views (inpaintings or templates)
  std::vector<std::string> overlays; // relative: skeleton overlays
  std::vector<int> view_ids;         // the fitted views
  std::vector<double> view_weights;  // final, one per fitted view
  std::vector<ReportCurve> curves;   // loss curves (log scale on y)
  std::optional<double> rank_score;
};

struct ReportResult {
  int rank = 0;
  std::string source;                // which fit it is, e.g. "stage001 of stage000_hyp001, hypothesis 0"
  std::vector<std::string> renders;  // relative: render_NNN.png
  std::vector<std::pair<std::string, std::string>> metrics;  // name, formatted value, in order
  std::vector<std::pair<std::string, std::string>> files;    // label, relative path (npz, obj, glb, ...)
};

struct ReportData {
  std::string title;                 // the prompt
  std::string mode;                  // "template" or "diffusion"
  std::string mode_note;             // e.g. "template mode: no image model was involved; ..."
  std::vector<std::pair<std::string, std::string>> facts;  // scene, point, body model, template, seed, ranking, ...
  std::vector<std::string> view_images;  // relative: the scene views
  std::vector<ReportFit> stage0, stage1;
  std::vector<ReportResult> results;
  std::vector<std::string> warnings;
};

// The page as text (everything HTML-escaped).
std::string render_report_html(const ReportData& data);
// Writes it atomically.
void write_report_html(const std::filesystem::path& path, const ReportData& data);

}  // namespace genzi::exporting
