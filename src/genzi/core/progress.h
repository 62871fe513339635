#pragma once
// Progress of a long loop: a redrawn bar when stderr is a terminal, otherwise a line every few seconds
// (CI logs and pipes stay readable).
#include <chrono>
#include <cstdint>
#include <string>

namespace genzi {

class Progress {
 public:
  Progress(std::string label, std::int64_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::int64_t steps = 1);
  void set(std::int64_t done);
  void finish();

 private:
  void draw(bool final_line);

  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace genzi
