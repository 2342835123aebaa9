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
#include <utility>

namespace bodybooth::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class YamlReader;

// The keys of one mapping, read strictly. Every key a read takes is known; the mapping's
// other keys are rejected after the reads (YamlReader::section), so the list of keys is
// the code that reads them.
class Section {
 public:
  // Sets `out` from the key's value when the key is present.
  template <typename T>
  void get(const std::string& key, T& out) {
    const YAML::Node n = take(key);
    if (!n)
      return;
    try {
      out = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, path(key) + ": \"" + YAML::Dump(n) + "\" is not a valid value");
    }
  }
  void millis(const std::string& key, std::chrono::milliseconds& out) {
    long v = out.count();
    get(key, v);
    out = std::chrono::milliseconds(v);
  }
  // A TCP port (0 only when `allow_any`: any free port).
  void port(const std::string& key, uint16_t& out, bool allow_any);
  // A file's path that must be given (not absent, not empty).
  void requiredPath(const std::string& key, std::filesystem::path& out);
  // The key's node (undefined when absent), taken as known: for a value read another way.
  YAML::Node take(const std::string& key);
  // Reads the key's mapping, when present, as a section of its own (YamlReader::section);
  // returns whether the key was there.
  template <typename Read>
  bool section(const std::string& key, Read&& read);
  // The dotted name of a key ("scan.countdown_ms").
  std::string path(const std::string& key) const;
  // Fails at the line of `key`, or of the mapping when `key` is "" or absent.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  friend class YamlReader;
  Section(const YamlReader& reader, const YAML::Node& map, std::string where)
      : reader_(reader), map_(map), where_(std::move(where)) {}
  void rejectUnread() const;

  const YamlReader& reader_;
  YAML::Node map_;
  std::string where_;
  std::set<std::string> taken_;
};

class YamlReader {
 public:
  explicit YamlReader(std::string origin) : origin_(std::move(origin)) {}

  // The document's root mapping; throws for a file that is not YAML or is empty.
  YAML::Node parse(const std::string& text) const;

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const;
  [[noreturn]] void fail(const std::string& what) const;

  // Reads the mapping `map` (dotted name `where`, "" at the root) with read(Section&), then
  // rejects every key the reads did not take.
  template <typename Read>
  void section(const YAML::Node& map, const std::string& where, Read&& read) const {
    if (!map.IsMap())
      fail(map, (where.empty() ? "the file" : where) + " must be a mapping");
    Section s(*this, map, where);
    read(s);
    s.rejectUnread();
  }

  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

template <typename Read>
bool Section::section(const std::string& key, Read&& read) {
  const YAML::Node n = take(key);
  if (!n)
    return false;
  reader_.section(n, path(key), std::forward<Read>(read));
  return true;
}

// The whole file as text; throws ConfigError naming it when it cannot be read.
std::string readConfigFile(const std::filesystem::path& path);

}  // namespace bodybooth::config
