#include "genzi/core/config.h"

#include "genzi/core/builtin_configs.h"

#include <yaml-cpp/yaml.h>

#include <sstream>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"

namespace genzi {


namespace {

std::vector<std::string> split_key(std::string_view key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.emplace_back(key.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (parts.back().empty()) throw Error("empty component in config key", {.field = std::string(key)});
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

enum class Kind { null, boolean, number, text, list, map };

Kind kind_of(const YAML::Node& node) {
  if (node.IsNull()) return Kind::null;
  if (node.IsSequence()) return Kind::list;
  if (node.IsMap()) return Kind::map;
  bool b;
  if (YAML::convert<bool>::decode(node, b)) return Kind::boolean;
  double d;
  if (YAML::convert<double>::decode(node, d)) return Kind::number;
  return Kind::text;
}

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::null: return "null";
    case Kind::boolean: return "a boolean";
    case Kind::number: return "a number";
    case Kind::text: return "text";
    case Kind::list: return "a list";
    case Kind::map: return "a section";
  }
  return "?";
}

std::string describe(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// Checks that `value` may replace `current` (same kind; null defaults accept a list or null).
void check_kind(const YAML::Node& current, const YAML::Node& value, const std::string& key, const std::string& origin) {
  const Kind want = kind_of(current);
  const Kind got = kind_of(value);
  const bool ok = want == got || want == Kind::null || got == Kind::null ||
                  (want == Kind::number && got == Kind::number) || (want == Kind::text && got != Kind::map && got != Kind::list);
  if (!ok) {
    throw Error("config value has the wrong kind",
                {.file = origin, .field = key, .value = describe(value), .expected = kind_name(want)});
  }
}

void merge_node(YAML::Node target, const YAML::Node& source, const std::string& prefix, const std::string& origin) {
  if (!source.IsMap()) throw Error("config must be a mapping of sections", {.file = origin, .field = prefix});
  for (const auto& entry : source) {
    if (!entry.first.IsScalar()) {
      throw Error("config keys must be plain names", {.file = origin, .field = prefix, .value = describe(entry.first)});
    }
    const std::string name = entry.first.as<std::string>();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (!target[name]) throw Error("unknown config key", {.file = origin, .field = key, .expected = "a key that configs/default.yaml declares"});
    YAML::Node current = target[name];
    if (current.IsMap()) {
      merge_node(current, entry.second, key, origin);
    } else {
      check_kind(current, entry.second, key, origin);
      target[name] = YAML::Clone(entry.second);
    }
  }
}

}  // namespace

struct Config::Impl {
  YAML::Node root;

  // Read-only walk: yaml-cpp's `node = other` assigns content, so the handle is moved with reset().
  YAML::Node lookup(std::string_view key) const {
    YAML::Node walk;
    walk.reset(root);
    for (const std::string& part : split_key(key)) {
      const YAML::Node& current = walk;
      if (!current.IsMap() || !current[part]) throw Error("unknown config key", {.field = std::string(key)});
      walk.reset(current[part]);
    }
    return walk;
  }
};

Config::Config(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Config::Config(const Config& other) : impl_(std::make_unique<Impl>(Impl{YAML::Clone(other.impl_->root)})) {}
Config& Config::operator=(const Config& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(Impl{YAML::Clone(other.impl_->root)});
  return *this;
}
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::~Config() = default;

Config Config::defaults() {
  auto impl = std::make_unique<Impl>();
  impl->root = YAML::Load(std::string(default_config_yaml));
  return Config(std::move(impl));
}

void Config::merge_yaml(std::string_view yaml_text, const std::string& origin) {
  YAML::Node source;
  try {
    source = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw Error(std::string("malformed YAML: ") + e.what(), {.file = origin});
  }
  if (source.IsNull()) return;  // an empty file changes nothing
  merge_node(impl_->root, source, "", origin);
}

void Config::merge_file(const std::filesystem::path& path) { merge_yaml(read_file(path), path.string()); }

void Config::apply_override(std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw Error("malformed override", {.field = "--set", .value = std::string(assignment), .expected = "key.sub=value"});
  }
  set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

void Config::set(std::string_view dotted_key, std::string_view yaml_value, const std::string& origin) {
  const std::vector<std::string> parts = split_key(dotted_key);
  YAML::Node value;
  try {
    value = YAML::Load(std::string(yaml_value));
  } catch (const YAML::Exception& e) {
    throw Error(std::string("malformed YAML value: ") + e.what(), {.file = origin, .field = std::string(dotted_key)});
  }
  // Build {a: {b: value}} and merge it, so overrides share the file path's checks.
  YAML::Node wrapped = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node level(YAML::NodeType::Map);
    level[*it] = wrapped;
    wrapped = level;
  }
  merge_node(impl_->root, wrapped, "", origin);
}

namespace {
template <class T>
T convert(const YAML::Node& node, std::string_view key, const char* expected) {
  T out;
  if (!YAML::convert<T>::decode(node, out)) {
    throw Error("config value has the wrong kind", {.field = std::string(key), .value = describe(node), .expected = expected});
  }
  return out;
}
}  // namespace

double Config::number(std::string_view key) const { return convert<double>(impl_->lookup(key), key, "a number"); }
int Config::integer(std::string_view key) const { return convert<int>(impl_->lookup(key), key, "an integer"); }
bool Config::flag(std::string_view key) const { return convert<bool>(impl_->lookup(key), key, "true or false"); }
std::string Config::text(std::string_view key) const { return convert<std::string>(impl_->lookup(key), key, "text"); }
std::vector<double> Config::numbers(std::string_view key) const {
  return convert<std::vector<double>>(impl_->lookup(key), key, "a list of numbers");
}
std::optional<std::vector<double>> Config::optional_numbers(std::string_view key) const {
  const YAML::Node node = impl_->lookup(key);
  if (node.IsNull()) return std::nullopt;
  return convert<std::vector<double>>(node, key, "a list of numbers or null");
}

bool Config::has(std::string_view key) const {
  try {
    impl_->lookup(key);
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::string Config::to_yaml() const {
  YAML::Emitter out;
  out << impl_->root;
  return std::string(out.c_str()) + "\n";
}

void Config::write(const std::filesystem::path& path) const { write_file_atomically(path, to_yaml()); }

}  // namespace genzi
