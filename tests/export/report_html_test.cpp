#include "genzi/export/report_html.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>

#include "genzi/core/atomic_file.h"
#include "test_browser.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::exporting {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

size_t count_of(const std::string& text, const std::string& part) {
  size_t count = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++count;
  return count;
}

// A run with every section filled; image paths have spaces and a subfolder, as real runs may.
ReportData sample_report() {
  ReportData data;
  data.title = "a person sitting on the sofa";
  data.mode = "template";
  data.mode_note = "template mode: poses come from the built-in interaction templates";
  data.facts = {{"scene", "room.glb"}, {"point", "(1.0, 2.0, 0.4)"}, {"seed", "7"}};
  data.view_images = {"views/view 000.png", "views/view 001.png"};

  ReportFit fit;
  fit.title = "stage 0, hypothesis 0";
  fit.status = "fitted";
  fit.message = "converged";
  fit.images = {"stage000/hyp 0/template_000.png"};
  fit.overlays = {"stage000/hyp 0/overlay_000.png"};
  fit.view_ids = {0, 1};
  fit.view_weights = {1.0, 0.25};
  fit.curves = {{"total", {0, 10, 20, 30}, {10.0, 4.0, 2.0, 1.0}}, {"data", {0, 10, 20, 30}, {1.0, 0.5, 0.2, 0.1}}};
  fit.rank_score = 0.75;
  data.stage0 = {fit};

  ReportFit skipped;
  skipped.title = "stage 1 of hypothesis 0";
  skipped.status = "skipped";
  skipped.message = "no view passed the keypoint check";
  data.stage1 = {skipped};

  ReportResult result;
  result.rank = 1;
  result.source = "stage000, hypothesis 0";
  result.renders = {"results/render_000.png"};
  result.metrics = {{"non-collision", "0.998"}, {"contact", "yes"}};
  result.files = {{"SMPL-X parameters", "results/body params.npz"}, {"mesh", "results/body.obj"}};
  data.results = {result};
  data.warnings = {"2 views were dropped"};
  return data;
}

TEST(ReportHtml, EscapesPromptMessagesAndTables) {
  ReportData data = sample_report();
  data.title = R"(sit <on> the "sofa" & rest)";
  data.stage0[0].message = "<script>alert(1)</script>";
  data.facts.emplace_back("<key>", "a & b");
  data.warnings = {R"(view "3" <dropped>)"};
  data.results[0].metrics.emplace_back("m<1>", "\"q\"");
  const std::string page = render_report_html(data);

  EXPECT_NE(page.find("sit &lt;on&gt; the &quot;sofa&quot; &amp; rest"), std::string::npos);
  EXPECT_EQ(page.find("<on>"), std::string::npos);
  EXPECT_NE(page.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(page.find("<script>alert"), std::string::npos);
  EXPECT_NE(page.find("<th>&lt;key&gt;</th><td>a &amp; b</td>"), std::string::npos);
  EXPECT_NE(page.find("view &quot;3&quot; &lt;dropped&gt;"), std::string::npos);
  EXPECT_NE(page.find("<th>m&lt;1&gt;</th><td>&quot;q&quot;</td>"), std::string::npos);
  EXPECT_EQ(count_of(page, "<script>"), 1u) << "only the page's own script";
}

TEST(ReportHtml, LinksEveryImageAndFileByEscapedRelativePath) {
  const std::string page = render_report_html(sample_report());
  for (const char* url : {"views/view%20000.png", "views/view%20001.png", "stage000/hyp%200/template_000.png",
                          "stage000/hyp%200/overlay_000.png", "results/render_000.png"}) {
    EXPECT_NE(page.find(std::string("src=\"") + url + "\""), std::string::npos) << url;
    EXPECT_NE(page.find(std::string("href=\"") + url + "\""), std::string::npos) << url;
  }
  EXPECT_EQ(count_of(page, "<img "), 5u);
  EXPECT_NE(page.find("href=\"results/body%20params.npz\">SMPL-X parameters</a>"), std::string::npos);
  EXPECT_NE(page.find("href=\"results/body.obj\">mesh</a>"), std::string::npos);
}

// Every value of `name="..."` in html, in order. A plain search: std::regex here set off GCC 12's
// -Wmaybe-uninitialized inside libstdc++ in the sanitizer build.
std::vector<std::string> attribute_values(const std::string& html, const std::string& name) {
  std::vector<std::string> values;
  const std::string opening = name + "=\"";
  for (size_t at = html.find(opening); at != std::string::npos; at = html.find(opening, at + 1)) {
    const size_t begin = at + opening.size();
    values.push_back(html.substr(begin, html.find('"', begin) - begin));
  }
  return values;
}

TEST(ReportHtml, NamesNoNetworkResource) {
  ReportData data = sample_report();
  // A path that looks like a URL stays a relative file name: its ':' is percent-encoded.
  data.view_images.push_back("http://example.com/x.png");
  data.results[0].files.emplace_back("odd", "https://example.com/y.npz");
  const std::string page = render_report_html(data);
  size_t attributes = 0;
  for (const char* name : {"src", "href", "xmlns"}) {
    for (const std::string& value : attribute_values(page, name)) {
      EXPECT_EQ(value.find("://"), std::string::npos) << value;
      EXPECT_NE(value.rfind("//", 0), 0u) << value;
      ++attributes;
    }
  }
  EXPECT_GT(attributes, 10u);
  EXPECT_NE(page.find("src=\"http%3A//example.com/x.png\""), std::string::npos);
  EXPECT_NE(page.find("href=\"https%3A//example.com/y.npz\""), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("url("), std::string::npos) << "no CSS resource either";

  // A page built from ordinary paths names no URL at all, not even the SVG namespace.
  const std::string plain = render_report_html(sample_report());
  EXPECT_EQ(plain.find("http://"), std::string::npos);
  EXPECT_EQ(plain.find("https://"), std::string::npos);
}

TEST(ReportHtml, BannerSaysPlainlyWhetherAnImageModelWasUsed) {
  ReportData data = sample_report();
  const std::string template_page = render_report_html(data);
  EXPECT_NE(template_page.find("class=\"banner mode-template\""), std::string::npos);
  EXPECT_NE(template_page.find("no image model was involved"), std::string::npos);
  EXPECT_NE(template_page.find(data.mode_note), std::string::npos);
  data.mode = "diffusion";
  const std::string diffusion_page = render_report_html(data);
  EXPECT_NE(diffusion_page.find("class=\"banner mode-diffusion\""), std::string::npos);
  EXPECT_EQ(diffusion_page.find("no image model was involved"), std::string::npos);
}

std::vector<std::string> polylines_of(const std::string& page, const std::string& term) {
  std::vector<std::string> points;
  const std::string opening = "<polyline class=\"curve\" data-term=\"" + term + "\" ";
  for (size_t at = page.find(opening); at != std::string::npos; at = page.find(opening, at + 1)) {
    const std::vector<std::string> values = attribute_values(page.substr(at, page.find('>', at) - at), "points");
    if (!values.empty()) points.push_back(values.front());
  }
  return points;
}

std::vector<std::pair<double, double>> parse_points(const std::string& points) {
  std::vector<std::pair<double, double>> out;
  std::istringstream in(points);
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

TEST(ReportHtml, LossCurvesBreakAtNaNAndUseLogY) {
  ReportData data = sample_report();
  data.stage0[0].curves = {
      {"total", {0, 1, 2, 3, 4, 5}, {100.0, 10.0, kNaN, 1.0, 0.1, 0.01}},
      {"penetration", {0, 1, 2, 3, 4, 5}, {kNaN, 0.5, kNaN, 0.0, 0.25, 0.125}},
      {"lonely", {0, 1, 2}, {kNaN, 3.0, kNaN}},
  };
  const std::string page = render_report_html(data);

  const auto total = polylines_of(page, "total");
  ASSERT_EQ(total.size(), 2u) << "the NaN splits the curve";
  const auto before = parse_points(total[0]), after = parse_points(total[1]);
  ASSERT_EQ(before.size(), 2u);
  ASSERT_EQ(after.size(), 3u);
  // One decade is the same height everywhere on a log axis.
  const double decade = before[1].second - before[0].second;
  EXPECT_GT(decade, 1.0);
  EXPECT_NEAR(after[1].second - after[0].second, decade, 0.15);
  EXPECT_NEAR(after[2].second - after[1].second, decade, 0.15);
  EXPECT_NEAR(after[0].second - before[1].second, decade, 0.15);
  EXPECT_LT(before[0].first, before[1].first);

  // 0.0 cannot sit on a log axis either: 0.5 alone becomes a point, 0.25 and 0.125 a line.
  EXPECT_EQ(polylines_of(page, "penetration").size(), 1u);
  EXPECT_EQ(count_of(page, "data-term=\"penetration\" cx="), 1u);
  EXPECT_EQ(count_of(page, "data-term=\"lonely\" cx="), 1u);
  EXPECT_NE(page.find("3 not shown"), std::string::npos) << "the legend says what was left out";
  EXPECT_EQ(page.find("nan,"), std::string::npos);
  EXPECT_EQ(page.find(",nan"), std::string::npos);
  EXPECT_EQ(page.find("inf"), std::string::npos);
  EXPECT_EQ(count_of(page, "<svg "), 1u);
}

TEST(ReportHtml, DrawsOneBarPerViewWeight) {
  const std::string page = render_report_html(sample_report());
  EXPECT_NE(page.find("view 0</span><span class=\"wbar\"><span style=\"width:100.0%\">"), std::string::npos);
  EXPECT_NE(page.find("view 1</span><span class=\"wbar\"><span style=\"width:25.0%\">"), std::string::npos);
}

TEST(ReportHtml, RejectsAbsolutePathsAndMismatchedLengths) {
  ReportData absolute = sample_report();
  absolute.stage0[0].overlays = {"/tmp/run/overlay.png"};
  test::expect_error([&] { render_report_html(absolute); }, {"stage0[0].overlays[0]", "/tmp/run/overlay.png", "relative"});

  ReportData weights = sample_report();
  weights.stage0[0].view_weights = {1.0};
  test::expect_error([&] { render_report_html(weights); }, {"stage0[0].view_weights", "1 weights"});

  ReportData curve = sample_report();
  curve.stage0[0].curves[1].values.pop_back();
  test::expect_error([&] { write_report_html(test::scratch_dir("report_html_bad") / "report.html", curve); },
                     {"stage0[0].curves[1] (data)", "report.html"});
}

TEST(ReportHtml, WritesThePageAtomically) {
  const fs::path dir = test::scratch_dir("report_html_write");
  const ReportData data = sample_report();
  write_report_html(dir / "run" / "report.html", data);
  EXPECT_EQ(read_file(dir / "run" / "report.html"), render_report_html(data));
  size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir / "run")) ++entries;
  EXPECT_EQ(entries, 1u) << "no temp file left behind";
}

// --- a real browser ---

void write_png(const fs::path& path, const cv::Scalar& colour) {
  fs::create_directories(path.parent_path());
  cv::Mat image(120, 160, CV_8UC3, colour);
  cv::circle(image, {80, 60}, 40, {255, 255, 255}, -1);
  ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
}

TEST(ReportHtmlBrowser, ChromiumLoadsEveryImageAndFlagsAMissingOne) {
  const std::string chromium = test::find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it)";

  const fs::path dir = test::scratch_dir("report_html_browser");
  const ReportData data = sample_report();
  for (const auto& path : data.view_images) write_png(dir / path, {200, 80, 30});
  write_png(dir / data.stage0[0].images[0], {30, 160, 60});
  write_png(dir / data.stage0[0].overlays[0], {30, 60, 200});
  write_png(dir / data.results[0].renders[0], {120, 120, 20});
  write_report_html(dir / "report.html", data);

  ReportData broken = data;
  broken.results[0].renders.push_back("results/render_001.png");  // never written
  write_report_html(dir / "broken.html", broken);

  const fs::path screenshot = dir / "report.png";
  const std::string dom = test::run_chromium(chromium, dir / "report.html", dir, screenshot);
  EXPECT_NE(dom.find("data-images=\"ok\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_EQ(dom.find("data-errors"), std::string::npos);

  const cv::Mat shot = cv::imread(screenshot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(shot.empty()) << "no screenshot at " << screenshot;
  EXPECT_EQ(shot.cols, 1200);
  double low = 0, high = 0;
  cv::Mat grey;
  cv::cvtColor(shot, grey, cv::COLOR_BGR2GRAY);
  cv::minMaxLoc(grey, &low, &high);
  EXPECT_GT(high - low, 100.0) << "the screenshot is (nearly) one colour";

  const std::string broken_dom = test::run_chromium(chromium, dir / "broken.html", dir);
  EXPECT_NE(broken_dom.find("data-images=\"broken: 1\""), std::string::npos) << broken_dom.substr(0, 2000);
  EXPECT_EQ(broken_dom.find("data-errors"), std::string::npos);
}

}  // namespace
}  // namespace genzi::exporting
