#include "common/config/yaml_reader.hpp"

#include <fstream>
#include <sstream>
#include <utility>

namespace bodybooth::config {

YAML::Node YamlReader::parse(const std::string& text) const {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin_ + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  if (!root || root.IsNull())
    throw ConfigError(origin_ + ": the file is empty");
  return root;
}

void YamlReader::fail(const YAML::Node& at, const std::string& what) const {
  const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
  throw ConfigError(origin_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

void YamlReader::fail(const std::string& what) const {
  throw ConfigError(origin_ + ": " + what);
}

void Section::port(const std::string& key, uint16_t& out, bool allow_any) {
  int v = out;
  get(key, v);
  if (v < (allow_any ? 0 : 1) || v > 65535)
    fail(key, path(key) + " " + std::to_string(v) + " is not a TCP port");
  out = static_cast<uint16_t>(v);
}

void Section::requiredPath(const std::string& key, std::filesystem::path& out) {
  std::string v;
  get(key, v);
  if (v.empty())
    fail("", path(key) + " is required");
  out = v;
}

YAML::Node Section::take(const std::string& key) {
  taken_.insert(key);
  return std::as_const(map_)[key];  // the const lookup adds no key to the mapping
}

std::string Section::path(const std::string& key) const {
  return where_.empty() ? key : where_ + "." + key;
}

void Section::fail(const std::string& key, const std::string& what) const {
  const YAML::Node n = key.empty() ? YAML::Node() : map_[key];
  reader_.fail(n && n.Mark().line >= 0 ? n : map_, what);
}

void Section::rejectUnread() const {
  for (const auto& kv : map_) {
    const std::string key = kv.first.as<std::string>();
    if (!taken_.contains(key))
      reader_.fail(kv.first, "unknown key \"" + path(key) + "\"");
  }
}

std::string readConfigFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path.string() + ": cannot open the configuration file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace bodybooth::config
