#pragma once
// Reading the pose oracles' raw little-endian arrays (tests/oracle/*pose*_oracle.py write them with a
// manifest.json entry {"file", "shape"}).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "genzi/core/image.h"

namespace genzi::test {

template <class T>
std::vector<T> read_raw(const std::filesystem::path& dir, const nlohmann::json& entry) {
  const std::filesystem::path path = dir / entry.at("file").get<std::string>();
  std::size_t count = 1;
  for (const auto& d : entry.at("shape")) count *= d.get<std::size_t>();
  std::vector<T> values(count);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(values.data()), std::streamsize(count * sizeof(T)));
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  return values;
}

inline nlohmann::json read_manifest(const std::filesystem::path& dir) {
  std::ifstream in(dir / "manifest.json");
  return nlohmann::json::parse(in);
}

inline Image8 read_raw_image(const std::filesystem::path& dir, const nlohmann::json& entry) {
  const auto& shape = entry.at("shape");
  Image8 image(shape[1].get<int>(), shape[0].get<int>(), shape[2].get<int>());
  image.data = read_raw<std::uint8_t>(dir, entry);
  return image;
}

inline std::array<double, 4> box_of(const nlohmann::json& box) {
  return {box[0].get<double>(), box[1].get<double>(), box[2].get<double>(), box[3].get<double>()};
}

}  // namespace genzi::test
