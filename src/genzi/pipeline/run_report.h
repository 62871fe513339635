#pragma once
// The report page's content (export/report_html.h) gathered from a run: its record, the hypothesis summaries,
// the files in the run folder (loss traces, images) and the results.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "genzi/export/report_html.h"
#include "genzi/pipeline/run_context.h"
#include "genzi/pipeline/run_record.h"

namespace genzi::pipeline {

exporting::ReportData report_data(const RunContext& c, const RunRecord& record, const std::vector<nlohmann::json>& stage0,
                                  const std::vector<nlohmann::json>& stage1, const nlohmann::json& results,
                                  const std::filesystem::path& run_dir);

}  // namespace genzi::pipeline
