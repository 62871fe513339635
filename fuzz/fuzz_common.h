#pragma once
// Shared by the libFuzzer entry points: inputs as spans, and quiet logs (the parsers warn on skipped
// npz members, which would flood the fuzzer's output).
#include <cstdint>
#include <span>

#include "genzi/core/log.h"

namespace genzi::fuzz {

inline std::span<const std::uint8_t> input(const std::uint8_t* data, std::size_t size) { return {data, size}; }

inline void quiet_logs() { genzi::log::set_level(genzi::log::Level::error); }

}  // namespace genzi::fuzz
