#include "appliance/daemon/config.hpp"

#include <optional>

#include "common/config/yaml_reader.hpp"
#include "common/seal/seal.hpp"
#include "common/sys/digest.hpp"

namespace bodybooth::daemon {

namespace {

void readCameras(config::Section& cams, DaemonConfig& c) {
  cams.get("backend", c.camera_backend);
  std::string dir;
  cams.get("replay_dir", dir);
  c.replay_dir = dir;
  camera::LibcameraConfig& lc = c.libcamera;
  cams.get("front", lc.front_id);
  cams.get("side", lc.side_id);
  cams.get("width", lc.width);
  cams.get("height", lc.height);
  cams.get("buffers", lc.buffers);
  cams.get("lock_exposure", lc.lock_exposure);
  if (c.camera_backend == "replay") {
    if (c.replay_dir.empty())
      cams.fail("", "cameras.replay_dir is required by the replay backend");
  } else if (c.camera_backend == "libcamera") {
    if (lc.width < 64 || lc.height < 64 || lc.width > 8192 || lc.height > 8192)
      cams.fail("", "cameras.width and cameras.height must be 64 … 8192");
    if (lc.buffers < 2 || lc.buffers > 16)
      cams.fail("buffers", "cameras.buffers must be 2 … 16 (drivers stream only with 2)");
  } else {
    cams.fail("backend",
              "cameras.backend \"" + c.camera_backend + "\" is not one of replay, libcamera");
  }
}

void readGpio(config::Section& gpio, DaemonConfig& c) {
  gpio.get("backend", c.gpio_backend);
  gpio.get("presses_ms", c.script_presses_ms);
  gpio::GpiodConfig& g = c.gpiod;
  std::string chip;
  gpio.get("chip", chip);
  // A line is its name, or its offset on gpio.chip.
  auto line = [&](const char* key, bool required) -> std::optional<gpio::LineRef> {
    const YAML::Node n = gpio.take(key);
    if (!n || (n.IsScalar() && n.Scalar().empty())) {
      if (required && c.gpio_backend == "libgpiod")
        gpio.fail("",
                  gpio.path(key) + " is required by the libgpiod backend (a line name or offset)");
      return std::nullopt;
    }
    gpio::LineRef ref;
    ref.chip = chip;
    int offset = -1;
    if (YAML::convert<int>::decode(n, offset)) {
      if (chip.empty() || offset < 0)
        gpio.fail(key, gpio.path(key) + ": an offset needs gpio.chip (or give the line's name)");
      ref.offset = offset;
    } else {
      gpio.get(key, ref.name);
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
  gpio.get("button_active_low", g.button_active_low);
  gpio.millis("debounce_ms", g.debounce);
  if (g.debounce.count() < 0 || g.debounce.count() > 500)
    gpio.fail("debounce_ms", "gpio.debounce_ms must be 0 … 500");
  if (c.gpio_backend != "script" && c.gpio_backend != "libgpiod")
    gpio.fail("backend", "gpio.backend \"" + c.gpio_backend + "\" is not one of script, libgpiod");
}

void readScan(config::Section& s, DaemonConfig& c) {
  s.millis("countdown_ms", c.session.countdown);
  s.millis("long_press_ms", c.session.long_press);
  s.millis("capture_timeout_ms", c.session.capture_timeout);
  s.millis("idle_refresh_ms", c.idle_refresh);
  long pulse = c.session.trigger_pulse.count();
  s.get("trigger_pulse_us", pulse);
  c.session.trigger_pulse = std::chrono::microseconds(pulse);
  s.get("max_skew_ms", c.session.max_skew_ms);
  s.get("max_retries", c.session.max_retries);
  if (c.idle_refresh.count() <= 0)
    s.fail("idle_refresh_ms", "scan.idle_refresh_ms must be positive");
}

// On-device vision (thesis §3.2.1: parameters the host may change on the fly).
void readVision(config::Section& root, DaemonConfig& c) {
  vision::SegmentationOptions& seg = c.session.pipeline.segmentation;
  root.section("segmentation", [&](config::Section& s) {
    s.get("prefilter_px", seg.prefilter_px);
    s.get("alpha_low", seg.alpha_low);
    s.get("alpha_high", seg.alpha_high);
    s.get("chroma_threshold", seg.chroma_threshold);
    s.get("booth_shadow", seg.booth_shadow);
    s.get("coverage", seg.coverage);
    s.get("shade_allowance", seg.shade_allowance);
    s.get("contact_shadow_height", seg.contact_shadow_height);
    s.get("contact_shadow_margin", seg.contact_shadow_margin);
    s.get("refine_passes", seg.refine_passes);
    s.get("gap_coverage", seg.gap_coverage);
    s.get("gap_contrast", seg.gap_contrast);
    s.get("light_compensate", seg.light_drift.compensate);
    s.get("light_tolerance", seg.light_drift.agreement_tolerance);
    s.get("light_max_change", seg.light_drift.max_gain_change);
    s.get("light_min_agreement", seg.light_drift.min_agreement);
  });
  vision::SilhouetteOptions& sil = c.session.pipeline.silhouette;
  root.section("silhouette", [&](config::Section& s) {
    s.get("open_px", sil.open_px);
    s.get("close_px", sil.close_px);
    s.get("min_area_fraction", sil.min_area_fraction);
    s.get("max_area_fraction", sil.max_area_fraction);
    s.get("min_height_fraction", sil.min_height_fraction);
    const YAML::Node cut = s.take("cut_row");
    if (cut && !cut.IsNull()) {
      int row = 0;
      s.get("cut_row", row);
      sil.fixed_cut_row = row;
    }
    s.get("cut_fraction_without_gap", sil.cut_fraction_without_gap);
    s.get("max_off_spot", sil.max_off_spot);
  });
  vision::JointOptions& joints = c.session.pipeline.joints;
  root.section("joints", [&](config::Section& s) {
    s.get("contour_t_arm", joints.contour_t_arm);
    s.get("contour_t_d", joints.contour_t_d);
    s.get("contour_t_angle_deg", joints.contour_t_angle_deg);
    s.get("contour_smoothing_px", joints.contour_smoothing_px);
    s.get("skeleton_t_arm", joints.skeleton_t_arm);
    s.get("skeleton_t_d", joints.skeleton_t_d);
    s.get("skeleton_t_angle_deg", joints.skeleton_t_angle_deg);
    s.get("max_arm_tilt_deg", joints.max_arm_tilt_deg);
    s.get("min_elbow_flexion_deg", joints.min_elbow_flexion_deg);
  });
  vision::LegOptions& legs = c.session.pipeline.legs;
  root.section("legs", [&](config::Section& s) {
    s.get("hip_from_top", legs.hip_from_top);
    s.get("knee_ratio", legs.knee_ratio);
    s.get("ankle_from", legs.ankle_from);
    s.get("ankle_to", legs.ankle_to);
    s.get("axis_margin", legs.axis_margin);
    s.get("min_crotch_height", legs.min_crotch_height);
    s.get("sole_band", legs.sole_band);
  });
}

void readUplink(config::Section& u, DaemonConfig& c) {
  uplink::UplinkConfig up;
  u.get("host", up.host);
  u.port("port", up.port, false);
  u.requiredPath("ca", up.tls.ca);
  u.requiredPath("cert", up.tls.cert);
  u.requiredPath("key", up.tls.key);
  u.millis("heartbeat_ms", up.heartbeat);
  u.millis("idle_timeout_ms", up.idle_timeout);
  u.millis("ack_timeout_ms", up.ack_timeout);
  u.millis("backoff_min_ms", up.backoff_min);
  u.millis("backoff_max_ms", up.backoff_max);
  u.millis("drain_ms", c.drain);
  up.booth_id = c.appliance_id;
  up.spool_dir = c.session.spool_dir;
  try {
    up.check();
  } catch (const std::invalid_argument& e) {
    u.fail("", e.what());
  }
  c.uplink = up;
}

}  // namespace

DaemonConfig parseConfig(const std::string& text, const std::string& origin) {
  config::YamlReader r(origin);
  DaemonConfig c;
  r.section(r.parse(text), "", [&](config::Section& root) {
    root.get("appliance_id", c.appliance_id);
    root.get("calibration_id", c.session.pipeline.provenance.calibration_id);
    std::string spool, seal_to;
    root.get("spool_dir", spool);
    c.session.spool_dir = spool;
    root.get("seal_to", seal_to);
    c.session.seal_to = seal_to;
    if (!seal_to.empty()) {
      try {
        seal::checkRecipient(seal_to);
      } catch (const seal::SealError& e) {
        root.fail("seal_to", std::string("seal_to: ") + e.what());
      }
    }
    root.get("exit_after_scans", c.exit_after_scans);
    if (c.exit_after_scans < 0)
      root.fail("exit_after_scans", "exit_after_scans must be 0 (serve) or a positive count");
    // Each section read as a whole, in this order: the uplink takes the booth's id and
    // spool directory read above.
    const auto sub = [&](const char* key, auto read) {
      root.section(key, [&](config::Section& s) { read(s, c); });
    };
    sub("cameras", readCameras);
    sub("gpio", readGpio);
    sub("scan", readScan);
    root.section("prompts", [&](config::Section& s) {
      for (const char* step : {"tpose", "joint", "arms_side"}) {
        std::string cmd;
        s.get(step, cmd);
        c.prompts[step] = cmd;
      }
    });
    readVision(root, c);
    root.get("keep_colour", c.session.pipeline.keep_colour);
    root.section("screen", [&](config::Section& s) {
      c.screen.enabled = true;
      s.get("listen", c.screen.listen_address);
      s.port("port", c.screen.port, true);
      std::string path;
      s.get("port_file", path);
      c.screen.port_file = path;
      path.clear();
      s.get("assets", path);
      c.screen.assets = path;
      boost::system::error_code ec;
      const auto address = boost::asio::ip::make_address(c.screen.listen_address, ec);
      if (ec || !address.is_loopback())
        s.fail("listen", "listen \"" + c.screen.listen_address +
                             "\" is not a loopback address (the screen is for the booth's own "
                             "display: 127.0.0.1 or ::1)");
    });
    sub("uplink", readUplink);
  });
  try {
    c.session.check();
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  c.session.pipeline.provenance.appliance_id = c.appliance_id;
  c.session.pipeline.provenance.config_digest = sys::sha256Digest(text);
  return c;
}

DaemonConfig loadConfig(const std::filesystem::path& path) {
  return parseConfig(config::readConfigFile(path), path.string());
}

}  // namespace bodybooth::daemon
