#include "genzi/nn/hf_cache.h"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <regex>
#include <system_error>
#include <vector>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"

namespace genzi::nn {

namespace fs = std::filesystem;

namespace {

// An empty variable is taken as unset: huggingface_hub would use "" as the current folder, which is never what an
// `export HF_HOME=` left behind meant.
std::optional<std::string> env(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  return std::string(value);
}

fs::path home_dir() {
  if (const auto home = env("HOME")) return *home;
  if (const passwd* entry = getpwuid(getuid()); entry != nullptr && entry->pw_dir != nullptr) return entry->pw_dir;
  throw Error("cannot find the home folder for the Hugging Face cache",
              {.field = "HOME", .expected = "HOME set, or HF_HUB_CACHE / HF_HOME naming the cache"});
}

// Users write these variables as "~/models" in files that no shell expands (.env, systemd units).
fs::path expand_user(const std::string& path) {
  if (path == "~") return home_dir();
  if (path.rfind("~/", 0) == 0) return home_dir() / path.substr(2);
  return path;
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

// The revision becomes a path under refs/ or snapshots/; "." / ".." / empty parts would step outside them.
bool is_safe_relative(const std::string& revision) {
  if (revision.empty() || revision.front() == '/' || revision.back() == '/') return false;
  for (const auto& part : fs::path(revision)) {
    if (part.empty() || part == "." || part == "..") return false;
  }
  return revision.find("//") == std::string::npos;
}

std::string download_command(const std::string& repo_id, const std::string& revision) {
  std::string command = "huggingface-cli download " + repo_id;
  if (revision != "main") command += " --revision " + revision;
  return command;
}

// "refs: main, v1; snapshots: 1a2b…" for errors about a revision the cached repository does not have.
std::string cached_revisions(const fs::path& repo_dir) {
  std::vector<std::string> refs, snapshots;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(repo_dir / "refs", ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file(ec)) refs.push_back(fs::relative(it->path(), repo_dir / "refs", ec).generic_string());
  }
  ec.clear();
  for (auto it = fs::directory_iterator(repo_dir / "snapshots", ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (it->is_directory(ec)) snapshots.push_back(it->path().filename().string());
  }
  std::sort(refs.begin(), refs.end());
  std::sort(snapshots.begin(), snapshots.end());
  const auto join = [](const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
    return out.empty() ? std::string("none") : out;
  };
  return "refs: " + join(refs) + "; snapshots: " + join(snapshots);
}

}  // namespace

fs::path hf_hub_cache_dir() {
  if (const auto cache = env("HF_HUB_CACHE")) return expand_user(*cache);
  if (const auto cache = env("HUGGINGFACE_HUB_CACHE")) return expand_user(*cache);
  if (const auto hf_home = env("HF_HOME")) return expand_user(*hf_home) / "hub";
  if (const auto xdg = env("XDG_CACHE_HOME")) return expand_user(*xdg) / "huggingface" / "hub";
  return home_dir() / ".cache" / "huggingface" / "hub";
}

bool looks_like_repo_id(const std::string& text) {
  // huggingface_hub's own id rule (letters, digits, '_', '.', '-'), plus genzi's @revision suffix.
  static const std::regex kRepoId(R"(^[A-Za-z0-9][\w.-]*/[\w.-]+(@[\w./-]+)?$)");
  return std::regex_match(text, kRepoId);
}

ModelLocation locate_model(const std::string& given, const std::string& flag) {
  std::error_code ec;
  if (given.empty() || fs::exists(given, ec) || !looks_like_repo_id(given)) return {.path = given};

  ModelLocation location;
  const auto at = given.find('@');
  location.repo_id = given.substr(0, at);
  location.revision = at == std::string::npos ? "main" : given.substr(at + 1);
  const std::string download = download_command(location.repo_id, location.revision);
  require(is_safe_relative(location.revision), "a revision is a ref name or a commit hash, not a path",
          {.field = flag, .value = given, .expected = "org/name@main, org/name@v1.0 or org/name@<commit hash>"});

  const fs::path cache = hf_hub_cache_dir();
  std::string folder_name = "models--" + location.repo_id;
  folder_name.replace(folder_name.find('/'), 1, "--");
  const fs::path repo_dir = cache / folder_name;
  require(fs::is_directory(repo_dir, ec),
          "neither a local path nor a Hugging Face repository in the local cache (" + cache.string() +
              ", from HF_HUB_CACHE / HF_HOME / ~/.cache/huggingface/hub)",
          {.file = repo_dir.string(), .field = flag, .value = given,
           .expected = "an existing folder, or the repository downloaded first: " + download});

  const fs::path ref_file = repo_dir / "refs" / location.revision;
  if (fs::is_regular_file(ref_file, ec)) {
    location.commit = trim(read_file(ref_file));
    // A "hash" with '/' or ".." would leave snapshots/; huggingface_hub only ever writes a bare hash here.
    require(is_safe_relative(location.commit) && location.commit.find('/') == std::string::npos,
            "the cached ref does not hold a commit hash",
            {.file = ref_file.string(), .field = flag, .value = "'" + location.commit + "'",
             .expected = "a commit hash; download the repository again: " + download});
  } else if (fs::is_directory(repo_dir / "snapshots" / location.revision, ec)) {
    location.commit = location.revision;  // org/name@<commit>: a snapshot named directly
  } else {
    throw Error(location.revision == "main"
                    ? "the cached repository has no refs/main (an interrupted download, or one of another revision)"
                    : "the cached repository has no ref or snapshot of this revision",
                {.file = ref_file.string(), .field = flag, .value = given,
                 .expected = "a ref under refs/ or a snapshot under snapshots/ (cached " + cached_revisions(repo_dir) +
                             "); download it: " + download});
  }

  location.path = repo_dir / "snapshots" / location.commit;
  require(fs::is_directory(location.path, ec), "the cached ref names a snapshot that is not in the cache",
          {.file = ref_file.string(), .field = flag, .value = location.commit,
           .expected = "the folder " + location.path.string() + " (cached " + cached_revisions(repo_dir) +
                       "); download it again: " + download});
  log::info(flag + " " + given + ": Hugging Face cache snapshot " + location.commit + " (" + location.path.string() + ")");
  return location;
}

void record_cache_source(const ModelLocation& model, nlohmann::json& record) {
  if (!model.from_hf_cache()) return;
  record["repo_id"] = model.repo_id;
  record["revision"] = model.revision;
  record["commit"] = model.commit;
}

fs::path resolve_model_location(const std::string& given, const std::string& flag) {
  return locate_model(given, flag).path;
}

}  // namespace genzi::nn
