#include "appliance/daemon/config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

namespace bodybooth::daemon {
namespace {

class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw ConfigError(origin_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
  }

  // Rejects keys the map does not know: a typo must not silently fall back to a default.
  void only(const YAML::Node& map, const std::string& where,
            const std::set<std::string>& keys) const {
    if (!map.IsMap())
      fail(map, where + " must be a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!keys.contains(key))
        fail(kv.first, "unknown key \"" + where + (where.empty() ? "" : ".") + key + "\"");
    }
  }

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
              booth::Millis& out) const {
    long v = out.count();
    get(map, key, path, v);
    out = booth::Millis(v);
  }

 private:
  std::string origin_;
};

}  // namespace

DaemonConfig parseConfig(const std::string& text, const std::string& origin) {
  Reader r(origin);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  DaemonConfig c;
  if (!root || root.IsNull())
    throw ConfigError(origin + ": the file is empty");
  r.only(root, "",
         {"appliance_id", "spool_dir", "cameras", "gpio", "scan", "prompts", "exit_after_scans"});
  r.get(root, "appliance_id", "appliance_id", c.appliance_id);
  std::string spool;
  r.get(root, "spool_dir", "spool_dir", spool);
  c.session.spool_dir = spool;
  r.get(root, "exit_after_scans", "exit_after_scans", c.exit_after_scans);
  if (c.exit_after_scans < 0)
    r.fail(root["exit_after_scans"], "exit_after_scans must be 0 (serve) or a positive count");
  if (const YAML::Node cams = root["cameras"]) {
    r.only(cams, "cameras", {"backend", "replay_dir"});
    r.get(cams, "backend", "cameras.backend", c.camera_backend);
    std::string dir;
    r.get(cams, "replay_dir", "cameras.replay_dir", dir);
    c.replay_dir = dir;
    if (c.camera_backend != "replay")
      r.fail(cams["backend"], "cameras.backend \"" + c.camera_backend +
                                  "\": this build has the replay backend only");
    if (c.replay_dir.empty())
      r.fail(cams, "cameras.replay_dir is required by the replay backend");
  }
  if (const YAML::Node gpio = root["gpio"]) {
    r.only(gpio, "gpio", {"backend", "presses_ms"});
    r.get(gpio, "backend", "gpio.backend", c.gpio_backend);
    r.get(gpio, "presses_ms", "gpio.presses_ms", c.script_presses_ms);
    if (c.gpio_backend != "script")
      r.fail(gpio["backend"],
             "gpio.backend \"" + c.gpio_backend + "\": this build has the script backend only");
  }
  if (const YAML::Node s = root["scan"]) {
    r.only(s, "scan",
           {"countdown_ms", "long_press_ms", "capture_timeout_ms", "trigger_pulse_us",
            "max_skew_ms", "max_retries", "idle_refresh_ms"});
    r.millis(s, "countdown_ms", "scan.countdown_ms", c.session.countdown);
    r.millis(s, "long_press_ms", "scan.long_press_ms", c.session.long_press);
    r.millis(s, "capture_timeout_ms", "scan.capture_timeout_ms", c.session.capture_timeout);
    r.millis(s, "idle_refresh_ms", "scan.idle_refresh_ms", c.idle_refresh);
    long pulse = c.session.trigger_pulse.count();
    r.get(s, "trigger_pulse_us", "scan.trigger_pulse_us", pulse);
    c.session.trigger_pulse = std::chrono::microseconds(pulse);
    r.get(s, "max_skew_ms", "scan.max_skew_ms", c.session.max_skew_ms);
    r.get(s, "max_retries", "scan.max_retries", c.session.max_retries);
  }
  if (const YAML::Node p = root["prompts"]) {
    r.only(p, "prompts", {"tpose", "joint", "arms_side"});
    for (const char* step : {"tpose", "joint", "arms_side"}) {
      std::string cmd;
      r.get(p, step, std::string("prompts.") + step, cmd);
      c.prompts[step] = cmd;
    }
  }
  if (c.idle_refresh.count() <= 0)
    r.fail(root["scan"], "scan.idle_refresh_ms must be positive");
  try {
    c.session.check();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin + ": " + e.what());
  }
  return c;
}

DaemonConfig loadConfig(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path.string() + ": cannot open the configuration file");
  std::ostringstream s;
  s << in.rdbuf();
  return parseConfig(s.str(), path.string());
}

}  // namespace bodybooth::daemon
