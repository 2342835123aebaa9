// bodyboothd's configuration: a commented YAML file (see systemd/bodyboothd.yaml), checked
// on load. Every error names the file, the line and the key.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "appliance/booth/session.hpp"
#include "appliance/camera/libcamera_cameras.hpp"
#include "appliance/gpio/gpiod_lines.hpp"
#include "appliance/screen/screen.hpp"
#include "appliance/uplink/uplink.hpp"
#include "common/config/yaml_reader.hpp"

namespace bodybooth::daemon {

using config::ConfigError;

struct DaemonConfig {
  std::string appliance_id = "booth";
  std::string camera_backend = "replay";       // replay or libcamera
  std::filesystem::path replay_dir;            // a capture directory (replay)
  camera::LibcameraConfig libcamera;           // (libcamera)
  std::string gpio_backend = "script";         // script or libgpiod
  std::vector<int> script_presses_ms;          // button presses, ms after start (script)
  gpio::GpiodConfig gpiod;                     // (libgpiod)
  booth::Millis idle_refresh{30000};           // background refresh period while idle
  std::map<std::string, std::string> prompts;  // step → shell command ("" = none)
  std::optional<uplink::UplinkConfig> uplink;  // unset: scans stay in the spool
  booth::Millis drain{30000};  // exit_after_scans: how long to wait for the uplink to deliver
  int exit_after_scans = 0;    // 0 = serve until stopped (tests and demos set it)
  booth::SessionConfig session;
  screen::ScreenConfig screen;  // the subject's screen (`screen:`)
};

// Parses and validates; `origin` (the path) starts every error message.
DaemonConfig parseConfig(const std::string& yaml, const std::string& origin);
DaemonConfig loadConfig(const std::filesystem::path& path);

}  // namespace bodybooth::daemon
