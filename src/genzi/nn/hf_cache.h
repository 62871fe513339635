#pragma once
// Hugging Face repository ids as model flags: `--sd org/name[@revision]` names a repository that is already in the
// local Hugging Face cache, found offline in huggingface_hub's layout as from_pretrained(..., local_files_only=True)
// finds it. genzi never downloads: a repository that is not cached is an error that says how to fetch it.
//
// <cache>/models--<org>--<name>/refs/<revision>     a commit hash
// <cache>/models--<org>--<name>/snapshots/<commit>/  the repository's files (symlinks into ../../blobs/)
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace genzi::nn {

// The cache huggingface_hub reads, in its order: $HF_HUB_CACHE, $HUGGINGFACE_HUB_CACHE (its older name),
// $HF_HOME/hub, $XDG_CACHE_HOME/huggingface/hub, ~/.cache/huggingface/hub. A leading "~/" is expanded to the home
// folder, as huggingface_hub expands it; a variable set to "" counts as unset. Read on every call, not cached.
std::filesystem::path hf_hub_cache_dir();

// "org/name" or "org/name@revision": exactly one slash before any '@', starting with a letter or digit (so "./x",
// "/x" and "~/x" are paths). Only the shape: whether such a repository exists is locate_model's question.
bool looks_like_repo_id(const std::string& text);

// What a model flag's value turned out to be.
// The {} initialisers keep GCC's -Wmissing-field-initializers quiet for {.path = p}.
struct ModelLocation {
  std::filesystem::path path{};  // what genzi loads: the value as given, or the repository's snapshot folder
  std::string repo_id{};         // "org/name" when the value was a cached repository id; empty for a local path
  std::string revision{};        // the ref or commit asked for ("main" without @revision); empty for a local path
  std::string commit{};          // the snapshot's commit hash; empty for a local path

  bool from_hf_cache() const { return !repo_id.empty(); }
};

// An existing local path always wins, and a value not shaped like a repository id stays a path (the loaders then
// report it missing). A repository id resolves to snapshots/<commit>, <commit> read from refs/<revision> or given
// as @<commit>; the snapshot it resolved to is logged. Errors name `flag`, the folder searched, the cache and the
// `huggingface-cli download` command. An empty value stays empty (an optional flag not given).
ModelLocation locate_model(const std::string& given, const std::string& flag);

// Adds "repo_id", "revision" and "commit" to a run record when the model came from the cache: the snapshot folder
// names only a commit, the id says which repository a later run should ask for again. A local path adds nothing.
void record_cache_source(const ModelLocation& model, nlohmann::json& record);

// locate_model(given, flag).path, for callers that need no record of where it came from.
std::filesystem::path resolve_model_location(const std::string& given, const std::string& flag);

}  // namespace genzi::nn
