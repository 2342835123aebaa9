#include "appliance/daemon/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <vector>

#include "common/config/yaml_reader.hpp"

namespace bodybooth::daemon {
namespace {

void setAt(YAML::Node node, const std::vector<std::string>& path, size_t i,
           const YAML::Node& value) {
  if (i + 1 == path.size()) {
    node[path[i]] = value;
    return;
  }
  YAML::Node child = node[path[i]];
  if (!child || child.IsNull())
    node[path[i]] = YAML::Node(YAML::NodeType::Map);
  else if (!child.IsMap())
    throw config::ConfigError("parameter " + path[i] + " is not a section");
  setAt(node[path[i]], path, i + 1, value);
}

}  // namespace

std::string setParameter(const std::string& yaml, const std::string& key,
                         const std::string& value) {
  std::vector<std::string> path;
  size_t start = 0;
  for (;;) {
    const size_t dot = key.find('.', start);
    path.push_back(key.substr(start, dot - start));
    if (path.back().empty())
      throw config::ConfigError("parameter \"" + key + "\" is not a dotted configuration key");
    if (dot == std::string::npos)
      break;
    start = dot + 1;
  }
  if (path.front() == "uplink" || path.front() == "appliance_id" || path.front() == "spool_dir")
    throw config::ConfigError("parameter " + key +
                              " changes only in the configuration file (then reload)");
  YAML::Node root, v;
  try {
    root = YAML::Load(yaml);
    v = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError("parameter " + key + ": \"" + value + "\" is not YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw config::ConfigError("the running configuration is not a mapping");
  setAt(root, path, 0, v);
  return YAML::Dump(root) + "\n";
}

}  // namespace bodybooth::daemon
