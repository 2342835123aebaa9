#include "appliance/daemon/config.hpp"

#include <optional>

#include "common/config/yaml_reader.hpp"

namespace bodybooth::daemon {

DaemonConfig parseConfig(const std::string& text, const std::string& origin) {
  config::YamlReader r(origin);
  const YAML::Node root = r.parse(text);
  DaemonConfig c;
  r.only(root, "",
         {"appliance_id", "spool_dir", "cameras", "gpio", "scan", "prompts", "uplink",
          "segmentation", "silhouette", "joints", "keep_colour", "exit_after_scans"});
  r.get(root, "appliance_id", "appliance_id", c.appliance_id);
  std::string spool;
  r.get(root, "spool_dir", "spool_dir", spool);
  c.session.spool_dir = spool;
  r.get(root, "exit_after_scans", "exit_after_scans", c.exit_after_scans);
  if (c.exit_after_scans < 0)
    r.fail(root["exit_after_scans"], "exit_after_scans must be 0 (serve) or a positive count");
  if (const YAML::Node cams = root["cameras"]) {
    r.only(
        cams, "cameras",
        {"backend", "replay_dir", "front", "side", "width", "height", "buffers", "lock_exposure"});
    r.get(cams, "backend", "cameras.backend", c.camera_backend);
    std::string dir;
    r.get(cams, "replay_dir", "cameras.replay_dir", dir);
    c.replay_dir = dir;
    camera::LibcameraConfig& lc = c.libcamera;
    r.get(cams, "front", "cameras.front", lc.front_id);
    r.get(cams, "side", "cameras.side", lc.side_id);
    r.get(cams, "width", "cameras.width", lc.width);
    r.get(cams, "height", "cameras.height", lc.height);
    r.get(cams, "buffers", "cameras.buffers", lc.buffers);
    r.get(cams, "lock_exposure", "cameras.lock_exposure", lc.lock_exposure);
    if (c.camera_backend == "replay") {
      if (c.replay_dir.empty())
        r.fail(cams, "cameras.replay_dir is required by the replay backend");
    } else if (c.camera_backend == "libcamera") {
      if (lc.width < 64 || lc.height < 64 || lc.width > 8192 || lc.height > 8192)
        r.fail(cams, "cameras.width and cameras.height must be 64 … 8192");
      if (lc.buffers < 2 || lc.buffers > 16)
        r.fail(cams["buffers"], "cameras.buffers must be 2 … 16 (drivers stream only with 2)");
    } else {
      r.fail(cams["backend"],
             "cameras.backend \"" + c.camera_backend + "\" is not one of replay, libcamera");
    }
  }
  if (const YAML::Node gpio = root["gpio"]) {
    r.only(gpio, "gpio",
           {"backend", "presses_ms", "chip", "button", "trigger_front", "trigger_side", "led_ready",
            "led_busy", "led_error", "button_active_low", "debounce_ms"});
    r.get(gpio, "backend", "gpio.backend", c.gpio_backend);
    r.get(gpio, "presses_ms", "gpio.presses_ms", c.script_presses_ms);
    gpio::GpiodConfig& g = c.gpiod;
    std::string chip;
    r.get(gpio, "chip", "gpio.chip", chip);
    // A line is its name, or its offset on gpio.chip.
    auto line = [&](const char* key, bool required) -> std::optional<gpio::LineRef> {
      const YAML::Node n = gpio[key];
      const std::string path = std::string("gpio.") + key;
      if (!n || (n.IsScalar() && n.Scalar().empty())) {
        if (required && c.gpio_backend == "libgpiod")
          r.fail(gpio, path + " is required by the libgpiod backend (a line name or offset)");
        return std::nullopt;
      }
      gpio::LineRef ref;
      ref.chip = chip;
      int offset = -1;
      if (YAML::convert<int>::decode(n, offset)) {
        if (chip.empty() || offset < 0)
          r.fail(n, path + ": an offset needs gpio.chip (or give the line's name)");
        ref.offset = offset;
      } else {
        r.get(gpio, key, path, ref.name);
      }
      return ref;
    };
    if (auto b = line("button", true))
      g.button = *b;
    if (auto t = line("trigger_front", true))
      g.trigger_front = *t;
    if (auto t = line("trigger_side", true))
      g.trigger_side = *t;
    g.led_ready = line("led_ready", false);
    g.led_busy = line("led_busy", false);
    g.led_error = line("led_error", false);
    r.get(gpio, "button_active_low", "gpio.button_active_low", g.button_active_low);
    r.millis(gpio, "debounce_ms", "gpio.debounce_ms", g.debounce);
    if (g.debounce.count() < 0 || g.debounce.count() > 500)
      r.fail(gpio["debounce_ms"], "gpio.debounce_ms must be 0 … 500");
    if (c.gpio_backend != "script" && c.gpio_backend != "libgpiod")
      r.fail(gpio["backend"],
             "gpio.backend \"" + c.gpio_backend + "\" is not one of script, libgpiod");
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
  // On-device vision (thesis §3.2.1: parameters the host may change on the fly).
  vision::SegmentationOptions& seg = c.session.pipeline.segmentation;
  if (const YAML::Node n = root["segmentation"]) {
    r.only(n, "segmentation",
           {"prefilter_px", "alpha_low", "alpha_high", "chroma_threshold", "booth_shadow",
            "coverage"});
    const auto field = r.fields(n, "segmentation");
    field("prefilter_px", seg.prefilter_px);
    field("alpha_low", seg.alpha_low);
    field("alpha_high", seg.alpha_high);
    field("chroma_threshold", seg.chroma_threshold);
    field("booth_shadow", seg.booth_shadow);
    field("coverage", seg.coverage);
  }
  vision::SilhouetteOptions& sil = c.session.pipeline.silhouette;
  if (const YAML::Node n = root["silhouette"]) {
    r.only(n, "silhouette",
           {"open_px", "close_px", "min_area_fraction", "max_area_fraction", "min_height_fraction",
            "cut_row"});
    const auto field = r.fields(n, "silhouette");
    field("open_px", sil.open_px);
    field("close_px", sil.close_px);
    field("min_area_fraction", sil.min_area_fraction);
    field("max_area_fraction", sil.max_area_fraction);
    field("min_height_fraction", sil.min_height_fraction);
    if (n["cut_row"] && !n["cut_row"].IsNull()) {
      int row = 0;
      field("cut_row", row);
      sil.fixed_cut_row = row;
    }
  }
  vision::JointOptions& joints = c.session.pipeline.joints;
  if (const YAML::Node n = root["joints"]) {
    r.only(n, "joints",
           {"contour_t_arm", "contour_t_d", "contour_t_angle_deg", "skeleton_t_arm", "skeleton_t_d",
            "skeleton_t_angle_deg"});
    const auto field = r.fields(n, "joints");
    field("contour_t_arm", joints.contour_t_arm);
    field("contour_t_d", joints.contour_t_d);
    field("contour_t_angle_deg", joints.contour_t_angle_deg);
    field("skeleton_t_arm", joints.skeleton_t_arm);
    field("skeleton_t_d", joints.skeleton_t_d);
    field("skeleton_t_angle_deg", joints.skeleton_t_angle_deg);
  }
  r.get(root, "keep_colour", "keep_colour", c.session.pipeline.keep_colour);

  if (const YAML::Node u = root["uplink"]) {
    r.only(u, "uplink",
           {"host", "port", "ca", "cert", "key", "heartbeat_ms", "idle_timeout_ms",
            "ack_timeout_ms", "backoff_min_ms", "backoff_max_ms", "drain_ms"});
    uplink::UplinkConfig up;
    r.get(u, "host", "uplink.host", up.host);
    r.port(u, "port", "uplink.port", up.port, false);
    for (auto [key, out] :
         {std::pair{"ca", &up.tls.ca}, {"cert", &up.tls.cert}, {"key", &up.tls.key}}) {
      std::string v;
      r.get(u, key, std::string("uplink.") + key, v);
      if (v.empty())
        r.fail(u, std::string("uplink.") + key + " is required");
      *out = v;
    }
    r.millis(u, "heartbeat_ms", "uplink.heartbeat_ms", up.heartbeat);
    r.millis(u, "idle_timeout_ms", "uplink.idle_timeout_ms", up.idle_timeout);
    r.millis(u, "ack_timeout_ms", "uplink.ack_timeout_ms", up.ack_timeout);
    r.millis(u, "backoff_min_ms", "uplink.backoff_min_ms", up.backoff_min);
    r.millis(u, "backoff_max_ms", "uplink.backoff_max_ms", up.backoff_max);
    r.millis(u, "drain_ms", "uplink.drain_ms", c.drain);
    up.booth_id = c.appliance_id;
    up.spool_dir = c.session.spool_dir;
    try {
      up.check();
    } catch (const std::invalid_argument& e) {
      r.fail(u, e.what());
    }
    c.uplink = up;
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
