#pragma once
// Outputs are written to a temporary name in the same folder and renamed into place, so a crash or a
// bad input never leaves a half-written file that looks complete.
#include <filesystem>
#include <functional>
#include <string_view>

namespace genzi {

// Calls write(temp_path), then renames temp_path to `path`. On any exception the temp file is removed
// and the exception propagates. Parent folders are created.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& temp_path)>& write);

// Writes bytes (text or binary) atomically.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// Reads a whole file; throws genzi::Error naming the file when it cannot be opened.
std::string read_file(const std::filesystem::path& path);

}  // namespace genzi
