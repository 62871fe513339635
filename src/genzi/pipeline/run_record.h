#pragma once
// run.json: what a run is (its fingerprint, mode, models, seed, software version) and the state of each step.
//
// {
//   "genzi_version": "...", "fingerprint": "<hex>", "inputs": {...}, "status": "running" | "complete" | "no_results",
//   "message": text, "mode": "template" | "diffusion", "source": {...}, "body_model": text, "seed": n,
//   "steps": {"views": {"status": "complete", "seconds": s, "finished": iso-time, ...}, ...},
//   "failures": [{"stage", "hypothesis", "dir", "reason"}], "ranking": {...}
// }
// A step is "running" while it works and "complete" only after its outputs are written; a run killed mid-step
// leaves it "running", so a resumed run redoes it and the run is never reported complete.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace genzi::pipeline {

class RunRecord {
 public:
  // Opens dir/run.json. A missing file starts a new record. A record with another fingerprint is refused with a
  // genzi::Error naming the file and what differs, unless `force`, which empties the folder first.
  static RunRecord open(const std::filesystem::path& dir, const std::string& fingerprint, const nlohmann::json& inputs,
                        bool force);

  bool is_complete(const std::string& step) const;
  void begin(const std::string& step);                                // "running", saved
  void complete(const std::string& step, nlohmann::json detail = {}); // "complete" + detail, saved
  nlohmann::json step_detail(const std::string& step) const;          // the detail given to complete()

  nlohmann::json& data() { return data_; }
  const nlohmann::json& data() const { return data_; }
  void save() const;  // atomic

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  nlohmann::json data_;
  double started_ = 0;  // of the step in progress (steady clock, s)
};

// A short, stable hex digest (64-bit FNV-1a) of text, and of a file's bytes (throws genzi::Error naming the file).
std::string digest_text(std::string_view text);
std::string digest_file(const std::filesystem::path& path);

}  // namespace genzi::pipeline
