#include "genzi/pipeline/run_record.h"

#include <gtest/gtest.h>

#include <fstream>

#include "genzi/core/atomic_file.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(RunRecord, StepsBecomeCompleteOnlyWhenFinishedAndSurviveReopening) {
  const fs::path dir = test::scratch_dir("run_record_steps");
  const json inputs = {{"prompt", "sit"}};
  {
    RunRecord record = RunRecord::open(dir, "abc", inputs, false);
    record.begin("views");
    EXPECT_FALSE(record.is_complete("views"));
    record.complete("views", {{"count", 3}});
    record.begin("stage000_hyp000");  // "killed" here
  }
  const RunRecord again = RunRecord::open(dir, "abc", inputs, false);
  EXPECT_TRUE(again.is_complete("views"));
  EXPECT_EQ(again.step_detail("views")["count"], 3);
  EXPECT_FALSE(again.is_complete("stage000_hyp000"));
  EXPECT_EQ(again.data()["status"], "running");
}

TEST(RunRecord, AnotherRunIsRefusedUnlessForced) {
  const fs::path dir = test::scratch_dir("run_record_refuse");
  RunRecord::open(dir, "first", {{"prompt", "sit"}}, false).complete("views");
  write_file_atomically(dir / "marker.txt", "x");
  test::expect_error([&] { RunRecord::open(dir, "second", {{"prompt", "lie"}}, false); },
                     {"another run", "prompt", "run.json", "--force"});
  const RunRecord forced = RunRecord::open(dir, "second", {{"prompt", "lie"}}, true);
  EXPECT_FALSE(forced.is_complete("views"));
  EXPECT_FALSE(fs::exists(dir / "marker.txt"));
}

TEST(RunRecord, AFolderThatIsNoRunIsNeverCleared) {
  const fs::path dir = test::scratch_dir("run_record_foreign");
  write_file_atomically(dir / "thesis.tex", "precious");
  test::expect_error([&] { RunRecord::open(dir, "x", json::object(), true); }, {"holds no genzi run", dir.string()});
  EXPECT_TRUE(fs::exists(dir / "thesis.tex"));
}

TEST(RunRecord, DigestsAreStableAndSensitive) {
  EXPECT_EQ(digest_text("genzi"), digest_text("genzi"));
  EXPECT_NE(digest_text("genzi"), digest_text("genzj"));
  EXPECT_EQ(digest_text("").size(), 16u);
  test::expect_error([] { digest_file("/nonexistent/file.glb"); }, {"/nonexistent/file.glb"});
}

}  // namespace
}  // namespace genzi::pipeline
