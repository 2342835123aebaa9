#include "appliance/daemon/config.hpp"

#include "common/config/yaml_reader.hpp"

namespace bodybooth::daemon {

DaemonConfig parseConfig(const std::string& text, const std::string& origin) {
  config::YamlReader r(origin);
  const YAML::Node root = r.parse(text);
  DaemonConfig c;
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
    r.fail(e.what());
  }
  return c;
}

DaemonConfig loadConfig(const std::filesystem::path& path) {
  return parseConfig(config::readConfigFile(path), path.string());
}

}  // namespace bodybooth::daemon
