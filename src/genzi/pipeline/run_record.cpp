#include "genzi/pipeline/run_record.h"

#include <chrono>
#include <ctime>
#include <fstream>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string iso_time() {
  const std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

// What of the inputs differs between the stored run and this one, for the refusal message.
std::string differences(const json& stored, const json& wanted) {
  std::string out;
  for (const auto& [key, value] : wanted.items()) {
    if (!stored.contains(key) || stored[key] != value) out += (out.empty() ? "" : ", ") + key;
  }
  return out.empty() ? "the resolved config" : out;
}

void clear_folder(const fs::path& dir) {
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) fs::remove_all(entry.path());
}

}  // namespace

std::string digest_text(std::string_view text) {
  std::uint64_t hash = 1469598103934665603ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

std::string digest_file(const fs::path& path) { return digest_text(read_file(path)); }

RunRecord RunRecord::open(const fs::path& dir, const std::string& fingerprint, const json& inputs, bool force) {
  RunRecord record;
  record.dir_ = dir;
  const fs::path file = dir / "run.json";
  if (fs::exists(file)) {
    json stored;
    try {
      stored = json::parse(read_file(file));
    } catch (const json::exception& e) {
      if (!force) {
        throw Error("the output folder holds an unreadable run.json", {.file = file.string(), .value = e.what(),
                                                                      .expected = "a genzi run, or --force to start over"});
      }
    }
    const bool same = stored.is_object() && stored.value("fingerprint", "") == fingerprint;
    if (!same && !force) {
      throw Error("the output folder holds another run (a different " +
                      differences(stored.is_object() ? stored.value("inputs", json::object()) : json::object(), inputs) + ")",
                  {.file = file.string(), .field = "fingerprint",
                   .expected = "the same scene, prompt, point, body and config as that run, another --out, or --force"});
    }
    if (same) {
      record.data_ = stored;
      log::info("resuming the run in " + dir.string());
      return record;
    }
    log::warn("--force: clearing " + dir.string());
    clear_folder(dir);
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    // Even --force leaves a folder alone that is not a genzi run: it may be anything.
    throw Error("the output folder is not empty and holds no genzi run (no run.json)",
                {.file = dir.string(), .expected = "an empty or new folder"});
  }
  fs::create_directories(dir);
  record.data_ = {{"genzi_version", GENZI_VERSION}, {"fingerprint", fingerprint}, {"inputs", inputs},
                  {"status", "running"}, {"message", ""}, {"steps", json::object()}, {"failures", json::array()},
                  {"created", iso_time()}};
  record.save();
  return record;
}

bool RunRecord::is_complete(const std::string& step) const {
  const json& steps = data_["steps"];
  return steps.contains(step) && steps[step].value("status", "") == "complete";
}

void RunRecord::begin(const std::string& step) {
  started_ = now_s();
  data_["steps"][step] = {{"status", "running"}, {"started", iso_time()}};
  data_["status"] = "running";
  save();
}

void RunRecord::complete(const std::string& step, json detail) {
  json entry = {{"status", "complete"}, {"finished", iso_time()}, {"seconds", now_s() - started_}};
  if (!detail.is_null()) entry["detail"] = std::move(detail);
  data_["steps"][step] = std::move(entry);
  save();
}

json RunRecord::step_detail(const std::string& step) const {
  const json& steps = data_["steps"];
  if (!steps.contains(step)) return json();
  return steps[step].value("detail", json());
}

void RunRecord::save() const { write_file_atomically(dir_ / "run.json", data_.dump(1) + "\n"); }

}  // namespace genzi::pipeline
