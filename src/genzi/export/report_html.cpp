#include "genzi/export/report_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <string_view>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"

namespace genzi::exporting {
namespace {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

// A relative path as a URL: every byte but unreserved characters and '/' is percent-encoded. Encoding ':'
// also means no path can turn into a scheme ("http:", "c:"), so the page never names a network resource.
std::string url_of(const std::string& relative, const std::string& field) {
  require(!relative.empty(), "empty path in the report", {.field = field, .expected = "a path relative to the report"});
  require(relative.front() != '/' && relative.front() != '\\', "absolute path in the report",
          {.field = field, .value = relative, .expected = "a path relative to the report, so the folder can move"});
  std::string out;
  for (const char c : relative) {
    const auto byte = static_cast<unsigned char>(c);
    const bool keep = (byte >= 'A' && byte <= 'Z') || (byte >= 'a' && byte <= 'z') || (byte >= '0' && byte <= '9') ||
                      byte == '-' || byte == '_' || byte == '.' || byte == '~' || byte == '/';
    if (keep) {
      out += c;
    } else {
      out += fmt::format("%{:02X}", byte);
    }
  }
  return out;
}

std::string file_name_of(const std::string& relative) {
  const auto slash = relative.find_last_of("/\\");
  return slash == std::string::npos ? relative : relative.substr(slash + 1);
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  return fmt::format("{:.4g}", value);
}

using Out = std::back_insert_iterator<std::string>;

void thumbnails(Out out, const std::vector<std::string>& paths, const std::string& field) {
  fmt::format_to(out, "<div class=\"thumbs\">\n");
  for (size_t i = 0; i < paths.size(); ++i) {
    const std::string url = url_of(paths[i], fmt::format("{}[{}]", field, i));
    const std::string name = escape(file_name_of(paths[i]));
    fmt::format_to(out,
                   "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\" title=\"{2}\"></a>"
                   "<figcaption>{1}</figcaption></figure>\n",
                   url, name, escape(paths[i]));
  }
  fmt::format_to(out, "</div>\n");
}

void key_value_table(Out out, const char* css_class, const std::vector<std::pair<std::string, std::string>>& rows) {
  fmt::format_to(out, "<table class=\"{}\">\n", css_class);
  for (const auto& [key, value] : rows) fmt::format_to(out, "<tr><th>{}</th><td>{}</td></tr>\n", escape(key), escape(value));
  fmt::format_to(out, "</table>\n");
}

// Bars are scaled to the largest weight of the fit: the robust weights of one fit are compared with each other.
void view_weight_bars(Out out, const ReportFit& fit, const std::string& field) {
  if (fit.view_weights.empty()) return;
  require(fit.view_weights.size() == fit.view_ids.size(), "view weights do not match the fitted views",
          {.field = field + ".view_weights", .value = std::to_string(fit.view_weights.size()) + " weights",
           .expected = std::to_string(fit.view_ids.size()) + ", one per view in view_ids"});
  double largest = 0.0;
  for (const double w : fit.view_weights)
    if (std::isfinite(w)) largest = std::max(largest, w);
  fmt::format_to(out, "<div class=\"weights\"><div class=\"label\">view weights (bars relative to the largest)</div>\n");
  for (size_t i = 0; i < fit.view_ids.size(); ++i) {
    const double w = fit.view_weights[i];
    const double share = (largest > 0.0 && std::isfinite(w) && w > 0.0) ? 100.0 * w / largest : 0.0;
    fmt::format_to(out,
                   "<div class=\"wrow\"><span class=\"wname\">view {}</span><span class=\"wbar\"><span "
                   "style=\"width:{:.1f}%\"></span></span><span class=\"wval\">{}</span></div>\n",
                   fit.view_ids[i], share, format_number(w));
  }
  fmt::format_to(out, "</div>\n");
}

// One colour per term name for the whole page, so a term looks the same in every card; "total" is black.
class TermColours {
 public:
  explicit TermColours(const ReportData& data) {
    for (const auto* stage : {&data.stage0, &data.stage1})
      for (const ReportFit& fit : *stage)
        for (const ReportCurve& curve : fit.curves)
          if (curve.name != "total" && !index_.contains(curve.name)) index_.emplace(curve.name, index_.size());
  }
  std::string colour(const std::string& name) const {
    static constexpr std::array<const char*, 10> kPalette = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                            "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    const auto found = index_.find(name);
    if (found == index_.end()) return "#000000";
    return kPalette[found->second % kPalette.size()];
  }
  // Past the palette, colours repeat with a dash pattern.
  bool dashed(const std::string& name) const {
    const auto found = index_.find(name);
    return found != index_.end() && found->second >= 10;
  }

 private:
  std::map<std::string, size_t> index_;
};

bool plottable(double value) { return std::isfinite(value) && value > 0.0; }

// Loss curves on a log10 y axis. NaN, infinite and non-positive values cannot sit on a log axis: they end the
// polyline, and the next plottable value starts a new one, so a gap shows where the value was missing.
void loss_chart(Out out, const ReportFit& fit, const std::string& field, const TermColours& colours) {
  if (fit.curves.empty()) {
    fmt::format_to(out, "<p class=\"muted\">No loss trace.</p>\n");
    return;
  }
  double x_min = INFINITY, x_max = -INFINITY, y_min = INFINITY, y_max = -INFINITY;
  for (size_t c = 0; c < fit.curves.size(); ++c) {
    const ReportCurve& curve = fit.curves[c];
    require(curve.steps.size() == curve.values.size(), "loss curve steps and values differ in length",
            {.field = fmt::format("{}.curves[{}] ({})", field, c, curve.name),
             .value = fmt::format("{} steps, {} values", curve.steps.size(), curve.values.size()),
             .expected = "one value per step"});
    for (size_t i = 0; i < curve.steps.size(); ++i) {
      if (!plottable(curve.values[i]) || !std::isfinite(curve.steps[i])) continue;
      x_min = std::min(x_min, curve.steps[i]);
      x_max = std::max(x_max, curve.steps[i]);
      y_min = std::min(y_min, std::log10(curve.values[i]));
      y_max = std::max(y_max, std::log10(curve.values[i]));
    }
  }
  if (!std::isfinite(x_min)) {
    fmt::format_to(out, "<p class=\"muted\">The loss trace has no positive finite values to plot.</p>\n");
    return;
  }
  if (x_max <= x_min) {
    x_min -= 1.0;
    x_max += 1.0;
  }
  const double decade_low = std::floor(y_min);
  const double decade_high = std::max(std::ceil(y_max), decade_low + 1.0);

  constexpr double kWidth = 460, kHeight = 200, kLeft = 52, kRight = 10, kTop = 8, kBottom = 24;
  const auto px = [&](double step) { return kLeft + (step - x_min) / (x_max - x_min) * (kWidth - kLeft - kRight); };
  const auto py = [&](double value) {
    return kTop + (decade_high - std::log10(value)) / (decade_high - decade_low) * (kHeight - kTop - kBottom);
  };

  fmt::format_to(out, "<div class=\"label\">loss curves (log scale)</div>\n");
  fmt::format_to(out, "<svg class=\"chart\" viewBox=\"0 0 {} {}\" role=\"img\" aria-label=\"loss curves, log scale\">\n",
                 kWidth, kHeight);
  for (double decade = decade_low; decade <= decade_high; decade += 1.0) {
    const double y = py(std::pow(10.0, decade));
    fmt::format_to(out, "<line class=\"grid\" x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\"/>", kLeft, y,
                   kWidth - kRight, y);
    fmt::format_to(out, "<text class=\"tick\" x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">1e{}</text>\n", kLeft - 4,
                   y + 4, static_cast<int>(decade));
  }
  fmt::format_to(out, "<text class=\"tick\" x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"start\">step {}</text>", kLeft,
                 kHeight - 6, format_number(x_min));
  fmt::format_to(out, "<text class=\"tick\" x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", kWidth - kRight,
                 kHeight - 6, format_number(x_max));

  for (const ReportCurve& curve : fit.curves) {
    const std::string colour = colours.colour(curve.name);
    const bool is_total = curve.name == "total";
    const std::string style = fmt::format("stroke:{};stroke-width:{}{}", colour, is_total ? 2.5 : 1.5,
                                          colours.dashed(curve.name) ? ";stroke-dasharray:5 3" : "");
    std::vector<std::pair<double, double>> run;
    const auto flush = [&] {
      if (run.size() == 1) {
        fmt::format_to(out, "<circle class=\"curve-point\" data-term=\"{}\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2\" fill=\"{}\"/>\n",
                       escape(curve.name), run[0].first, run[0].second, colour);
      } else if (run.size() > 1) {
        fmt::format_to(out, "<polyline class=\"curve\" data-term=\"{}\" style=\"{}\" points=\"", escape(curve.name), style);
        for (size_t i = 0; i < run.size(); ++i)
          fmt::format_to(out, "{}{:.1f},{:.1f}", i == 0 ? "" : " ", run[i].first, run[i].second);
        fmt::format_to(out, "\"><title>{}</title></polyline>\n", escape(curve.name));
      }
      run.clear();
    };
    for (size_t i = 0; i < curve.steps.size(); ++i) {
      if (plottable(curve.values[i]) && std::isfinite(curve.steps[i])) {
        run.emplace_back(px(curve.steps[i]), py(curve.values[i]));
      } else {
        flush();
      }
    }
    flush();
  }
  fmt::format_to(out, "</svg>\n<ul class=\"legend\">\n");
  for (const ReportCurve& curve : fit.curves) {
    std::string last = "no value";
    size_t hidden = 0;
    for (size_t i = 0; i < curve.values.size(); ++i) {
      if (plottable(curve.values[i])) last = format_number(curve.values[i]);
      else ++hidden;
    }
    fmt::format_to(out, "<li><span class=\"swatch\" style=\"background:{}\"></span>{} <span class=\"muted\">last {}{}</span></li>\n",
                   colours.colour(curve.name), escape(curve.name), last,
                   hidden == 0 ? "" : fmt::format(", {} not shown (nan or &le; 0)", hidden));
  }
  fmt::format_to(out, "</ul>\n");
}

void fit_card(Out out, const ReportFit& fit, const std::string& field, const TermColours& colours) {
  const bool known_status = fit.status == "fitted" || fit.status == "skipped" || fit.status == "failed";
  fmt::format_to(out, "<article class=\"card\">\n<h3>{} <span class=\"status status-{}\">{}</span></h3>\n",
                 escape(fit.title), known_status ? fit.status : "other", escape(fit.status));
  if (!fit.message.empty()) fmt::format_to(out, "<p class=\"message\">{}</p>\n", escape(fit.message));
  if (fit.rank_score) fmt::format_to(out, "<p>rank score: <b>{}</b></p>\n", format_number(*fit.rank_score));
  if (!fit.images.empty()) {
    fmt::format_to(out, "<div class=\"label\">views</div>\n");
    thumbnails(out, fit.images, field + ".images");
  }
  if (!fit.overlays.empty()) {
    fmt::format_to(out, "<div class=\"label\">skeleton overlays</div>\n");
    thumbnails(out, fit.overlays, field + ".overlays");
  }
  view_weight_bars(out, fit, field);
  loss_chart(out, fit, field, colours);
  fmt::format_to(out, "</article>\n");
}

void stage_section(Out out, const char* id, const char* heading, const std::vector<ReportFit>& fits,
                   const TermColours& colours) {
  fmt::format_to(out, "<section id=\"{}\">\n<h2>{}</h2>\n", id, heading);
  if (fits.empty()) fmt::format_to(out, "<p class=\"muted\">No fits in this stage.</p>\n");
  fmt::format_to(out, "<div class=\"cards\">\n");
  for (size_t i = 0; i < fits.size(); ++i) fit_card(out, fits[i], fmt::format("{}[{}]", id, i), colours);
  fmt::format_to(out, "</div>\n</section>\n");
}

void results_section(Out out, const std::vector<ReportResult>& results) {
  fmt::format_to(out, "<section id=\"results\">\n<h2>Ranked results</h2>\n");
  if (results.empty()) fmt::format_to(out, "<p class=\"muted\">No results.</p>\n");
  std::vector<size_t> order(results.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return results[a].rank < results[b].rank; });
  for (const size_t i : order) {
    const ReportResult& result = results[i];
    const std::string field = fmt::format("results[{}]", i);
    fmt::format_to(out, "<article class=\"card result\">\n<h3>#{} <span class=\"muted\">{}</span></h3>\n", result.rank,
                   escape(result.source));
    thumbnails(out, result.renders, field + ".renders");
    if (!result.metrics.empty()) key_value_table(out, "metrics", result.metrics);
    if (!result.files.empty()) {
      fmt::format_to(out, "<ul class=\"files\">\n");
      for (size_t f = 0; f < result.files.size(); ++f) {
        const auto& [label, path] = result.files[f];
        fmt::format_to(out, "<li><a href=\"{}\">{}</a> <span class=\"muted\">{}</span></li>\n",
                       url_of(path, fmt::format("{}.files[{}]", field, f)), escape(label), escape(path));
      }
      fmt::format_to(out, "</ul>\n");
    }
    fmt::format_to(out, "</article>\n");
  }
  fmt::format_to(out, "</section>\n");
}

void mode_banner(Out out, const ReportData& data) {
  std::string headline;
  std::string css = "mode-other";
  if (data.mode == "template") {
    headline = "Template mode: no image model was involved";
    css = "mode-template";
  } else if (data.mode == "diffusion") {
    headline = "Diffusion mode: the human hypotheses were painted by an image model";
    css = "mode-diffusion";
  } else {
    headline = "Mode: " + (data.mode.empty() ? std::string("not stated") : data.mode);
  }
  fmt::format_to(out, "<div class=\"banner {}\" id=\"mode\" data-mode=\"{}\">\n<div class=\"headline\">{}</div>\n", css,
                 escape(data.mode), escape(headline));
  if (!data.mode_note.empty()) fmt::format_to(out, "<p>{}</p>\n", escape(data.mode_note));
  if (!data.warnings.empty())
    fmt::format_to(out, "<p><a href=\"#warnings\">{} warning{}</a> below.</p>\n", data.warnings.size(),
                   data.warnings.size() == 1 ? "" : "s");
  fmt::format_to(out, "<p id=\"image-status\" class=\"muted\"></p>\n</div>\n");
}

constexpr std::string_view kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:0 auto;max-width:1400px;padding:16px 24px;color:#1a1a1a;background:#fafafa}
h1{font-size:22px;margin:4px 0 12px}h2{font-size:18px;margin:24px 0 8px;border-bottom:1px solid #ccc}h3{font-size:15px;margin:0 0 6px}
.banner{border-radius:6px;padding:10px 16px;margin:8px 0 16px;border:2px solid}
.banner .headline{font-size:20px;font-weight:700}.banner p{margin:4px 0}
.mode-template{background:#fff3cd;border-color:#d39e00}.mode-diffusion{background:#dbeafe;border-color:#1d4ed8}
.mode-other{background:#eee;border-color:#666}
table{border-collapse:collapse;margin:6px 0}th,td{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f0f0;font-weight:600}
.thumbs{display:grid;grid-template-columns:repeat(auto-fill,minmax(150px,1fr));gap:8px;margin:4px 0 8px}
.thumbs figure{margin:0}.thumbs img{width:100%;height:auto;display:block;background:#ddd;border:1px solid #ccc}
.thumbs figcaption{font-size:11px;color:#555;overflow:hidden;text-overflow:ellipsis;white-space:nowrap}
img.broken{outline:3px solid #c00;min-height:40px}
.cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(520px,1fr));gap:12px}
.card{background:#fff;border:1px solid #ccc;border-radius:6px;padding:10px 12px}
.status{font-size:12px;padding:1px 8px;border-radius:10px;color:#fff;vertical-align:middle}
.status-fitted{background:#2e7d32}.status-skipped{background:#757575}.status-failed{background:#c62828}.status-other{background:#5d4037}
.message{background:#f6f6f6;padding:4px 8px;border-left:3px solid #999;white-space:pre-wrap}
.label{font-size:12px;color:#555;margin-top:6px}.muted{color:#666}
.weights{margin:6px 0}.wrow{display:flex;align-items:center;gap:6px;font-size:12px}
.wname{width:56px}.wbar{flex:0 0 220px;height:10px;background:#eee}.wbar span{display:block;height:100%;background:#4a78b5}
.chart{width:100%;max-width:460px;height:auto;background:#fff;display:block;margin-top:6px}
.chart .grid{stroke:#e2e2e2;stroke-width:1}.chart .tick{font-size:10px;fill:#555}.chart polyline{fill:none}
.legend{list-style:none;padding:0;margin:2px 0;font-size:12px;columns:2}
.swatch{display:inline-block;width:12px;height:4px;margin-right:5px;vertical-align:middle}
.warnings li{color:#8a4b00}
)";

// Marks <body> once every image has had its chance: data-images="ok" or "broken: N" (the browser test reads it),
// and data-errors if any script error happened.
constexpr std::string_view kScript = R"(
(function () {
  var errors = [];
  function markErrors() {
    if (document.body && errors.length) document.body.dataset.errors = errors.length + ': ' + errors[0];
  }
  window.onerror = function (message, source, line) {
    errors.push(String(message) + (line ? ' (line ' + line + ')' : ''));
    markErrors();
    return false;
  };
  window.addEventListener('load', function () {
    var images = document.images, broken = 0;
    for (var i = 0; i < images.length; i++) {
      if (!(images[i].complete && images[i].naturalWidth > 0)) {
        broken++;
        images[i].classList.add('broken');
      }
    }
    document.body.dataset.images = broken ? 'broken: ' + broken : 'ok';
    var status = document.getElementById('image-status');
    if (status) status.textContent = broken ? broken + ' of ' + images.length + ' images did not load (outlined in red)'
                                            : 'all ' + images.length + ' images loaded';
    markErrors();
  });
})();
)";

}  // namespace

std::string render_report_html(const ReportData& data) {
  std::string page;
  page.reserve(64 * 1024);
  Out out = std::back_inserter(page);
  const std::string title = data.title.empty() ? std::string("(no prompt)") : data.title;
  fmt::format_to(out,
                 "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                 "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                 "<title>genzi: {}</title>\n<style>{}</style>\n<script>{}</script>\n</head>\n<body>\n",
                 escape(title), kStyle, kScript);
  fmt::format_to(out, "<h1>{}</h1>\n", escape(title));
  mode_banner(out, data);

  fmt::format_to(out, "<section id=\"facts\">\n<h2>Run</h2>\n");
  key_value_table(out, "facts", data.facts);
  fmt::format_to(out, "</section>\n<section id=\"views\">\n<h2>Scene views</h2>\n");
  if (data.view_images.empty()) fmt::format_to(out, "<p class=\"muted\">No scene views.</p>\n");
  else thumbnails(out, data.view_images, "view_images");
  fmt::format_to(out, "</section>\n");

  const TermColours colours(data);
  stage_section(out, "stage0", "Stage 0: hypotheses", data.stage0, colours);
  stage_section(out, "stage1", "Stage 1: refinement", data.stage1, colours);
  results_section(out, data.results);

  fmt::format_to(out, "<section id=\"warnings\">\n<h2>Warnings</h2>\n");
  if (data.warnings.empty()) {
    fmt::format_to(out, "<p class=\"muted\">No warnings.</p>\n");
  } else {
    fmt::format_to(out, "<ul class=\"warnings\">\n");
    for (const std::string& warning : data.warnings) fmt::format_to(out, "<li>{}</li>\n", escape(warning));
    fmt::format_to(out, "</ul>\n");
  }
  fmt::format_to(out, "</section>\n</body>\n</html>\n");
  return page;
}

void write_report_html(const std::filesystem::path& path, const ReportData& data) {
  std::string page;
  try {
    page = render_report_html(data);
  } catch (const Error& e) {
    throw e.with_file(path.string());
  }
  write_file_atomically(path, page);
}

}  // namespace genzi::exporting
