#include "genzi/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace genzi {
namespace {
constexpr auto tty_interval = std::chrono::milliseconds(100);
constexpr auto line_interval = std::chrono::seconds(5);
}  // namespace

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)),
      total_(std::max<std::int64_t>(total, 1)),
      tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::int64_t steps) { set(done_ + steps); }

void Progress::set(std::int64_t done) {
  done_ = std::clamp<std::int64_t>(done, 0, total_);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ >= (tty_ ? std::chrono::duration_cast<std::chrono::milliseconds>(tty_interval)
                                : std::chrono::duration_cast<std::chrono::milliseconds>(line_interval))) {
    last_draw_ = now;
    draw(false);
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
  if (tty_) {
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %lld/%lld %.1fs%s", label_.c_str(), filled,
                 "##############################", width - filled, "", static_cast<long long>(done_),
                 static_cast<long long>(total_), seconds, final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %lld/%lld (%.0f%%) %.1fs\n", label_.c_str(), static_cast<long long>(done_),
                 static_cast<long long>(total_), 100.0 * fraction, seconds);
  }
  std::fflush(stderr);
}

}  // namespace genzi
