#include "genzi/nn/json_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "genzi/core/atomic_file.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {

JsonConfig parse(const std::string& text) { return JsonConfig("config.json", nlohmann::json::parse(text)); }

TEST(JsonConfig, ReadsTypedFieldsWithDefaults) {
  const JsonConfig config = parse(R"({"in_channels": 9, "eps": 1e-5, "act_fn": "silu", "upcast": null,
                                      "heads": [5, 10, 20, 20]})");
  EXPECT_EQ(config.require<int>("in_channels"), 9);
  EXPECT_DOUBLE_EQ(config.get<double>("eps", 1.0), 1e-5);
  EXPECT_EQ(config.get<std::string>("act_fn", "gelu"), "silu");
  EXPECT_FALSE(config.has("upcast"));  // null means "use the default", as diffusers writes it
  EXPECT_TRUE(config.get<bool>("upcast", true));
  EXPECT_EQ(config.get_int_list("heads", 4, {}), (std::vector<int>{5, 10, 20, 20}));
}

TEST(JsonConfig, OneIntegerStandsForEveryListEntry) {
  const JsonConfig config = parse(R"({"attention_head_dim": 8})");
  EXPECT_EQ(config.get_int_list("attention_head_dim", 3, {}), (std::vector<int>{8, 8, 8}));
}

TEST(JsonConfig, ErrorsNameTheFieldAndTheType) {
  const JsonConfig config = parse(R"({"in_channels": "nine", "heads": [1, 2]})");
  test::expect_error([&] { config.require<int>("in_channels"); }, {"config.json", "in_channels", "an integer", "nine"});
  test::expect_error([&] { config.require<int>("out_channels"); }, {"missing", "out_channels"});
  test::expect_error([&] { config.get_int_list("heads", 4, {}); }, {"heads", "4 entries"});
}

TEST(JsonConfig, ReadsPythonsNonFiniteFloats) {
  const auto dir = test::scratch_dir("nn_json_config_non_finite");
  write_file_atomically(dir / "scheduler_config.json",
                        R"({"lambda_min_clipped": -Infinity, "cap": Infinity, "x": NaN, "name": "NaN -Infinity"})");
  const JsonConfig config = read_json_config(dir / "scheduler_config.json");
  EXPECT_EQ(config.require<double>("lambda_min_clipped"), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(config.require<double>("cap"), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(config.require<double>("x")));
  EXPECT_EQ(config.require<std::string>("name"), "NaN -Infinity");  // words inside strings stay as they are
}

TEST(JsonConfig, ReadRejectsMissingAndMalformedFiles) {
  const auto dir = test::scratch_dir("nn_json_config");
  test::expect_error([&] { read_json_config(dir / "absent.json"); }, {"absent.json", "not found"});
  write_file_atomically(dir / "bad.json", "{\"a\": ");
  test::expect_error([&] { read_json_config(dir / "bad.json"); }, {"bad.json", "not valid JSON"});
  write_file_atomically(dir / "list.json", "[1, 2]");
  test::expect_error([&] { read_json_config(dir / "list.json"); }, {"list.json", "not a JSON object"});
}

}  // namespace
}  // namespace genzi::nn
