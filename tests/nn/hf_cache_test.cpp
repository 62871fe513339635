#include "genzi/nn/hf_cache.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "test_command.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::nn {
namespace {
namespace fs = std::filesystem;

constexpr const char* kCacheVariables[] = {"HF_HUB_CACHE", "HUGGINGFACE_HUB_CACHE", "HF_HOME", "XDG_CACHE_HOME", "HOME"};
constexpr const char* kMainCommit = "0123456789abcdef0123456789abcdef01234567";
constexpr const char* kTagCommit = "fedcba9876543210fedcba9876543210fedcba98";

// Sets the cache variables for one test and puts back what the process had, so the order of tests never matters.
class CacheEnvironment {
 public:
  CacheEnvironment() {
    for (const char* name : kCacheVariables) {
      const char* value = std::getenv(name);
      saved_.push_back(value ? std::optional<std::string>(value) : std::nullopt);
      if (std::string(name) != "HOME") unsetenv(name);
    }
  }
  ~CacheEnvironment() {
    for (std::size_t i = 0; i < saved_.size(); ++i) {
      if (saved_[i]) setenv(kCacheVariables[i], saved_[i]->c_str(), 1);
      else unsetenv(kCacheVariables[i]);
    }
  }
  CacheEnvironment(const CacheEnvironment&) = delete;
  CacheEnvironment& operator=(const CacheEnvironment&) = delete;

  void set(const char* name, const std::string& value) { setenv(name, value.c_str(), 1); }
  void unset(const char* name) { unsetenv(name); }

 private:
  std::vector<std::optional<std::string>> saved_;
};

// Runs a test in `dir` (relative repository-shaped paths are looked up there) and goes back afterwards.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const fs::path& dir) : previous_(fs::current_path()) { fs::current_path(dir); }
  ~WorkingDirectory() { fs::current_path(previous_); }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  fs::path previous_;
};

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  write_file_atomically(path, text);
}

// A snapshot as huggingface_hub writes it: the file lives in blobs/ under its hash, the snapshot holds a relative
// symlink to it.
void add_snapshot(const fs::path& repo, const std::string& commit, const std::string& blob, const std::string& config) {
  write(repo / "blobs" / blob, config);
  fs::create_directories(repo / "snapshots" / commit);
  fs::create_symlink(fs::path("..") / ".." / "blobs" / blob, repo / "snapshots" / commit / "config.json");
}

// <cache>/models--org--name with refs/main -> kMainCommit and refs/v1.0 -> kTagCommit.
fs::path make_cache(const std::string& name) {
  const fs::path cache = test::scratch_dir(name) / "hub";
  const fs::path repo = cache / "models--org--name";
  add_snapshot(repo, kMainCommit, "a1b2c3", R"({"model_type": "clip", "which": "main"})");
  add_snapshot(repo, kTagCommit, "d4e5f6", R"({"model_type": "clip", "which": "tag"})");
  write(repo / "refs" / "main", kMainCommit);
  write(repo / "refs" / "v1.0", std::string(kTagCommit) + "\n");  // a trailing newline from a hand edit is tolerated
  return cache;
}

TEST(HfCache, CacheFolderFollowsHuggingfaceHubPrecedence) {
  CacheEnvironment env;
  env.set("HOME", "/home/someone");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/home/someone/.cache/huggingface/hub"));
  env.set("XDG_CACHE_HOME", "/xdg");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/xdg/huggingface/hub"));
  env.set("HF_HOME", "~/hf");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/home/someone/hf/hub"));
  env.set("HUGGINGFACE_HUB_CACHE", "/legacy/hub");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/legacy/hub"));
  env.set("HF_HUB_CACHE", "/new/hub");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/new/hub"));
  env.set("HF_HUB_CACHE", "");  // set but empty counts as unset
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/legacy/hub"));
  env.unset("HUGGINGFACE_HUB_CACHE");
  env.unset("HF_HOME");
  EXPECT_EQ(hf_hub_cache_dir(), fs::path("/xdg/huggingface/hub"));
}

TEST(HfCache, TellsRepositoryIdsFromPaths) {
  for (const char* id : {"openai/clip-vit-base-patch32", "sd2-community/stable-diffusion-2-inpainting", "a/b",
                         "usyd-community/vitpose-base-simple@main", "org/name@refs/pr/1", "Org_1/name.v2@0123abc"})
    EXPECT_TRUE(looks_like_repo_id(id)) << id;
  for (const char* path : {"name", "./org/name", "/org/name", "~/name", "org/name/unet", "org/", "/name", ".org/name",
                           "org/name@", "org/name@a@b", "org/na me", "models/pose.onnx/x", ""})
    EXPECT_FALSE(looks_like_repo_id(path)) << path;
}

TEST(HfCache, ResolvesThroughRefsMainAndSymlinkedBlobs) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_main");
  env.set("HF_HUB_CACHE", cache.string());
  const ModelLocation location = locate_model("org/name", "--clip");
  EXPECT_EQ(location.path, cache / "models--org--name" / "snapshots" / kMainCommit);
  EXPECT_EQ(location.repo_id, "org/name");
  EXPECT_EQ(location.revision, "main");
  EXPECT_EQ(location.commit, kMainCommit);
  EXPECT_TRUE(location.from_hf_cache());
  ASSERT_TRUE(fs::is_symlink(location.path / "config.json"));
  EXPECT_EQ(read_file(location.path / "config.json"), R"({"model_type": "clip", "which": "main"})");
  EXPECT_EQ(resolve_model_location("org/name", "--clip"), location.path);

  env.unset("HF_HUB_CACHE");  // the same cache found through HF_HOME
  env.set("HF_HOME", cache.parent_path().string());
  EXPECT_EQ(resolve_model_location("org/name", "--clip"), location.path);
}

TEST(HfCache, ResolvesARevisionByRefOrCommit) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_revision");
  env.set("HF_HUB_CACHE", cache.string());
  const fs::path tag_snapshot = cache / "models--org--name" / "snapshots" / kTagCommit;
  const ModelLocation by_ref = locate_model("org/name@v1.0", "--sd");
  EXPECT_EQ(by_ref.path, tag_snapshot);
  EXPECT_EQ(by_ref.revision, "v1.0");
  EXPECT_EQ(by_ref.commit, kTagCommit);
  EXPECT_EQ(read_file(by_ref.path / "config.json"), R"({"model_type": "clip", "which": "tag"})");
  const ModelLocation by_commit = locate_model(std::string("org/name@") + kTagCommit, "--sd");
  EXPECT_EQ(by_commit.path, tag_snapshot);
  EXPECT_EQ(by_commit.commit, kTagCommit);

  test::expect_error([&] { locate_model("org/name@v2", "--sd"); },
                     {"'--sd'", "no ref or snapshot", "refs: main, v1.0", kMainCommit,
                      "huggingface-cli download org/name --revision v2"});
  test::expect_error([&] { locate_model("org/name@../../x", "--sd"); }, {"'--sd'", "not a path"});
}

TEST(HfCache, AnExistingLocalFolderWins) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_local");
  env.set("HF_HUB_CACHE", cache.string());
  const fs::path work = test::scratch_dir("nn_hf_cache_local_work");
  fs::create_directories(work / "org" / "name");
  const WorkingDirectory inside(work);
  const ModelLocation location = locate_model("org/name", "--sd");
  EXPECT_EQ(location.path, fs::path("org/name"));
  EXPECT_FALSE(location.from_hf_cache());
  EXPECT_TRUE(location.commit.empty());
}

TEST(HfCache, PathsAndEmptyValuesStayAsGiven) {
  CacheEnvironment env;
  env.set("HF_HUB_CACHE", test::scratch_dir("nn_hf_cache_paths").string());
  for (const char* path : {"", "./org/name", "/no/such/folder", "models/pose/vitpose", "pose.onnx"}) {
    const ModelLocation location = locate_model(path, "--pose");
    EXPECT_EQ(location.path, fs::path(path)) << path;
    EXPECT_FALSE(location.from_hf_cache()) << path;
  }
}

TEST(HfCache, AnUncachedRepositorySaysHowToDownloadIt) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_missing");
  env.set("HF_HUB_CACHE", cache.string());
  test::expect_error([&] { locate_model("sd2-community/stable-diffusion-2-inpainting", "--sd"); },
                     {"'--sd'", "huggingface-cli download sd2-community/stable-diffusion-2-inpainting", cache.string(),
                      (cache / "models--sd2-community--stable-diffusion-2-inpainting").string(),
                      "found sd2-community/stable-diffusion-2-inpainting"});
}

TEST(HfCache, BrokenRefsAreReported) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_broken");
  env.set("HF_HUB_CACHE", cache.string());
  const fs::path repo = cache / "models--org--name";

  write(repo / "refs" / "main", "1111111111111111111111111111111111111111");  // a snapshot that was never written
  test::expect_error([&] { locate_model("org/name", "--clip"); },
                     {"'--clip'", "names a snapshot that is not in the cache", "1111111111111111111111111111111111111111",
                      (repo / "refs" / "main").string(), "huggingface-cli download org/name"});

  write(repo / "refs" / "main", "\n");
  test::expect_error([&] { locate_model("org/name", "--clip"); }, {"does not hold a commit hash"});

  fs::remove(repo / "refs" / "main");
  test::expect_error([&] { locate_model("org/name", "--clip"); },
                     {"'--clip'", "no refs/main", "snapshots: " + std::string(kMainCommit), "huggingface-cli download org/name"});
}

// The commands take ids the same way; `genzi models check` is the one that needs no weights to show it (its JSON
// report is written for failing folders too, and this snapshot holds only a config).
TEST(HfCache, ModelsCheckTakesARepositoryId) {
  CacheEnvironment env;
  const fs::path cache = make_cache("nn_hf_cache_models_check");
  env.set("HF_HUB_CACHE", cache.string());
  const fs::path json_file = cache.parent_path() / "check.json";
  test::expect_error([&] { test::run_command(add_models_command, "models", {"check", "org/name", "--json", json_file.string()}); },
                     {"problems"});
  const nlohmann::json report = nlohmann::json::parse(read_file(json_file));
  EXPECT_EQ(report["dir"], (cache / "models--org--name" / "snapshots" / kMainCommit).string());
  EXPECT_EQ(report["repo_id"], "org/name");
  EXPECT_EQ(report["revision"], "main");
  EXPECT_EQ(report["commit"], kMainCommit);
  test::expect_error([&] { test::run_command(add_models_command, "models", {"check", "org/absent"}); },
                     {"'DIR'", "huggingface-cli download org/absent"});
}

}  // namespace
}  // namespace genzi::nn
