// Reading commented YAML configuration files strictly: unknown keys and values of the wrong
// type are errors naming the file, the line and the key, so that a typo never falls back to
// a default in silence.
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

namespace bodybooth::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class YamlReader {
 public:
  explicit YamlReader(std::string origin) : origin_(std::move(origin)) {}

  // The document's root mapping; throws for a file that is not YAML or is empty.
  YAML::Node parse(const std::string& text) const;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const;
  [[noreturn]] void fail(const std::string& what) const;

  // Rejects keys the mapping does not know; `where` is its dotted path ("" at the root).
  void only(const YAML::Node& map, const std::string& where,
            const std::set<std::string>& keys) const;

  // Sets `out` from map[key] when the key is present; `path` is its dotted name.
  template <typename T>
  void get(const YAML::Node& map, const std::string& key, const std::string& path, T& out) const {
    const YAML::Node n = map[key];
    if (!n)
      return;
    try {
      out = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(n, path + ": \"" + YAML::Dump(n) + "\" is not a valid value");
    }
  }

  void millis(const YAML::Node& map, const std::string& key, const std::string& path,
              std::chrono::milliseconds& out) const {
    long v = out.count();
    get(map, key, path, v);
    out = std::chrono::milliseconds(v);
  }

  // A TCP port (0 only when `allow_any`: any free port).
  void port(const YAML::Node& map, const std::string& key, const std::string& path, uint16_t& out,
            bool allow_any) const {
    int v = out;
    get(map, key, path, v);
    if (v < (allow_any ? 0 : 1) || v > 65535)
      fail(map[key], path + " " + std::to_string(v) + " is not a TCP port");
    out = static_cast<uint16_t>(v);
  }

  // A setter for the keys of one section: field("alpha_low", out) reads section.alpha_low.
  auto fields(const YAML::Node& section, const std::string& name) const {
    return [this, section, name](const char* key, auto& out) {
      get(section, key, name + "." + key, out);
    };
  }

  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

// The whole file as text; throws ConfigError naming it when it cannot be read.
std::string readConfigFile(const std::filesystem::path& path);

}  // namespace bodybooth::config
