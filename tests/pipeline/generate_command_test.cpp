// `genzi generate` in process: the command as registered by apps/genzi/cmd_generate.cpp, and its bad input.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "test_command.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::pipeline {
namespace {

namespace fs = std::filesystem;

void run(std::vector<std::string> args) { test::run_command(add_generate_command, "generate", std::move(args)); }

TEST(GenerateCommand, AMissingSceneIsNamed) {
  const fs::path out = test::scratch_dir("generate_command_missing");
  test::expect_error([&] { run({"--scene", "/no/such/room.glb", "--prompt", "sit", "--at", "0,0,0", "--out", out.string()}); },
                     {"/no/such/room.glb", "--scene"});
  EXPECT_FALSE(fs::exists(out / "report.html"));
}

TEST(GenerateCommand, AMalformedPointIsNamed) {
  const fs::path out = test::scratch_dir("generate_command_at");
  for (const char* at : {"1,2", "a,b,c", "1,2,3,4", "nan,0,0"}) {
    test::expect_error([&] { run({"--scene", "builtin:room", "--prompt", "sit", "--at", at, "--out", out.string()}); }, {"--at"});
  }
}

TEST(GenerateCommand, APointInMidAirIsRefusedBeforeAnyResult) {
  const fs::path out = test::scratch_dir("generate_command_air") / "run";
  test::expect_error([&] { run({"--scene", "builtin:room", "--prompt", "sit on the bench", "--at", "40,0,1", "--out", out.string()}); },
                     {"point"});
  EXPECT_FALSE(fs::exists(out / "report.html"));
  EXPECT_FALSE(fs::exists(out / "results"));
}

TEST(GenerateCommand, AnEmptyPromptIsRefused) {
  const fs::path out = test::scratch_dir("generate_command_prompt");
  test::expect_error([&] { run({"--scene", "builtin:room", "--prompt", "", "--at", "0,0,0", "--out", out.string()}); }, {"--prompt"});
}

}  // namespace
}  // namespace genzi::pipeline
