#include "common/config/yaml_reader.hpp"

#include <fstream>
#include <sstream>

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

void YamlReader::only(const YAML::Node& map, const std::string& where,
                      const std::set<std::string>& keys) const {
  if (!map.IsMap())
    fail(map, (where.empty() ? "the file" : where) + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!keys.contains(key))
      fail(kv.first, "unknown key \"" + where + (where.empty() ? "" : ".") + key + "\"");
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
