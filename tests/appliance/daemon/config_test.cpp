// bodyboothd's configuration: the shipped, commented file is valid; every mistake names the
// file, the line and the key.
#include "appliance/daemon/config.hpp"

#include "appliance/daemon/parameters.hpp"
#include "common/sys/digest.hpp"

#include <gtest/gtest.h>

namespace bodybooth::daemon {
namespace {

std::string error(const std::string& yaml) {
  try {
    parseConfig(yaml, "booth.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(DaemonConfigTest, TheShippedFileIsValid) {
  const DaemonConfig c = loadConfig(std::string(BODYBOOTH_SYSTEMD_DIR) + "/bodyboothd.yaml");
  EXPECT_EQ(c.appliance_id, "booth-1");
  EXPECT_EQ(c.session.spool_dir, "/var/spool/bodybooth");
  EXPECT_EQ(c.session.countdown.count(), 3000);
  EXPECT_EQ(c.session.max_retries, 2);
  EXPECT_EQ(c.script_presses_ms, std::vector<int>{1000});
  EXPECT_EQ(c.prompts.at("joint"), "");
}

// Each scan names its booth, the booth's calibration and the digest of its configuration.
TEST(DaemonConfigTest, TheScansProvenanceComesFromTheConfiguration) {
  const std::string text = "appliance_id: booth-7\ncalibration_id: sha256:abcd\nspool_dir: /s\n";
  const pipeline::Provenance p = parseConfig(text, "x").session.pipeline.provenance;
  EXPECT_EQ(p.appliance_id, "booth-7");
  EXPECT_EQ(p.calibration_id, "sha256:abcd");
  EXPECT_EQ(p.config_digest, sys::sha256Digest(text));
  EXPECT_NE(
      parseConfig(text + "keep_colour: false\n", "x").session.pipeline.provenance.config_digest,
      p.config_digest);
  // SHA-256 of "abc" (FIPS 180-2's example).
  EXPECT_EQ(sys::sha256Digest("abc"),
            "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(DaemonConfigTest, ValuesAreRead) {
  const DaemonConfig c = parseConfig(
      "spool_dir: /s\ncameras: {backend: replay, replay_dir: /r}\nscan: {max_skew_ms: 2.5, "
      "countdown_ms: 10}\nprompts: {tpose: 'say hello'}\nexit_after_scans: 3\n",
      "x");
  EXPECT_EQ(c.replay_dir, "/r");
  EXPECT_DOUBLE_EQ(c.session.max_skew_ms, 2.5);
  EXPECT_EQ(c.session.countdown.count(), 10);
  EXPECT_EQ(c.prompts.at("tpose"), "say hello");
  EXPECT_EQ(c.exit_after_scans, 3);
}

TEST(DaemonConfigTest, MistakesAreNamedWithTheirLine) {
  EXPECT_EQ(error("spool_dir: /s\nspoool: 1\n"), "booth.yaml:2: unknown key \"spoool\"");
  EXPECT_EQ(error("spool_dir: /s\nscan:\n  countdwn_ms: 5\n"),
            "booth.yaml:3: unknown key \"scan.countdwn_ms\"");
  // The known keys are the ones read: a section's typo is named after its reads ran.
  EXPECT_EQ(error("spool_dir: /s\nsegmentation:\n  alpha_low: 0.4\n  alpha_lo: 0.4\n"),
            "booth.yaml:4: unknown key \"segmentation.alpha_lo\"");
  EXPECT_EQ(error("spool_dir: /s\nsilhouette: {cut_row: ~, cut_rows: 3}\n"),
            "booth.yaml:2: unknown key \"silhouette.cut_rows\"");
  EXPECT_EQ(error("spool_dir: /s\ngpio: {backend: script, led_redy: 3}\n"),
            "booth.yaml:2: unknown key \"gpio.led_redy\"");
  EXPECT_EQ(error("spool_dir: /s\nscan: 5\n"), "booth.yaml:2: scan must be a mapping");
  EXPECT_EQ(error("spool_dir: /s\nscan: {max_retries: many}\n"),
            "booth.yaml:2: scan.max_retries: \"many\" is not a valid value");
  EXPECT_NE(error("spool_dir: /s\nscan: {max_retries: -1}\n").find("max_retries must be in"),
            std::string::npos);
  EXPECT_NE(error("cameras: {backend: replay, replay_dir: /r}\n").find("spool_dir is not set"),
            std::string::npos);
  EXPECT_EQ(error("spool_dir: /s\ncameras: {backend: v4l2}\n"),
            "booth.yaml:2: cameras.backend \"v4l2\" is not one of replay, libcamera");
  EXPECT_NE(error("spool_dir: /s\ncameras: {backend: replay}\n").find("replay_dir is required"),
            std::string::npos);
  EXPECT_NE(error("spool_dir: [unclosed\n").find("booth.yaml:"), std::string::npos);
  EXPECT_EQ(error(""), "booth.yaml: the file is empty");
  EXPECT_THROW(loadConfig("/nonexistent.yaml"), ConfigError);
}

TEST(DaemonConfigTest, VisionAndUplinkSectionsAreRead) {
  const DaemonConfig c = parseConfig(
      "appliance_id: b7\nspool_dir: /s\nsegmentation: {chroma_threshold: 9.5}\n"
      "silhouette: {cut_row: 700}\njoints: {contour_t_angle_deg: 150}\nkeep_colour: false\n"
      "legs: {hip_from_top: 0.46, ankle_to: 0.12}\n"
      "uplink: {host: h, port: 9000, ca: /ca, cert: /c, key: /k, heartbeat_ms: 100}\n",
      "x");
  EXPECT_FLOAT_EQ(c.session.pipeline.segmentation.chroma_threshold, 9.5f);
  EXPECT_EQ(c.session.pipeline.silhouette.fixed_cut_row, 700);
  EXPECT_DOUBLE_EQ(c.session.pipeline.joints.contour_t_angle_deg, 150);
  EXPECT_FALSE(c.session.pipeline.keep_colour);
  EXPECT_DOUBLE_EQ(c.session.pipeline.legs.hip_from_top, 0.46);
  EXPECT_DOUBLE_EQ(c.session.pipeline.legs.ankle_to, 0.12);
  ASSERT_TRUE(c.uplink);
  EXPECT_EQ(c.uplink->host, "h");
  EXPECT_EQ(c.uplink->port, 9000);
  EXPECT_EQ(c.uplink->booth_id, "b7");
  EXPECT_EQ(c.uplink->spool_dir, "/s");
  EXPECT_EQ(c.uplink->heartbeat.count(), 100);
  EXPECT_FALSE(parseConfig("spool_dir: /s\n", "x").uplink);

  EXPECT_EQ(error("spool_dir: /s\nuplink: {host: h, ca: /ca, cert: /c}\n"),
            "booth.yaml:2: uplink.key is required");
  EXPECT_EQ(error("spool_dir: /s\nuplink: {host: h, ca: a, cert: c, key: k, port: 0}\n"),
            "booth.yaml:2: uplink.port 0 is not a TCP port");
  EXPECT_NE(error("spool_dir: /s\nsegmentation: {coverage: 2}\n").find("coverage"),
            std::string::npos);
  EXPECT_NE(error("spool_dir: /s\nlegs: {ankle_from: 0.2}\n").find("ankle_from"),
            std::string::npos);
}

TEST(DaemonConfigTest, HardwareBackendsAreRead) {
  const DaemonConfig c = parseConfig(
      "spool_dir: /s\ncameras: {backend: libcamera, front: 'platform/vimc.0 Sensor B', width: "
      "1280, height: 960}\ngpio: {backend: libgpiod, chip: gpiochip1, button: 17, trigger_front: "
      "cam0-trigger, trigger_side: cam1-trigger, led_error: 5, debounce_ms: 30}\n",
      "x");
  EXPECT_EQ(c.camera_backend, "libcamera");
  EXPECT_EQ(c.libcamera.front_id, "platform/vimc.0 Sensor B");
  EXPECT_EQ(c.libcamera.side_id, "");
  EXPECT_EQ(c.libcamera.width, 1280);
  EXPECT_TRUE(c.libcamera.lock_exposure);  // by default a camera must lock its exposure
  EXPECT_FALSE(
      parseConfig("spool_dir: /s\ncameras: {backend: libcamera, lock_exposure: false}\n", "x")
          .libcamera.lock_exposure);
  EXPECT_EQ(c.gpio_backend, "libgpiod");
  EXPECT_EQ(c.gpiod.button.describe(), "gpiochip1 line 17");
  EXPECT_EQ(c.gpiod.trigger_front.describe(), "line \"cam0-trigger\" on gpiochip1");
  ASSERT_TRUE(c.gpiod.led_error);
  EXPECT_EQ(c.gpiod.led_error->offset, 5);
  EXPECT_FALSE(c.gpiod.led_ready);
  EXPECT_EQ(c.gpiod.debounce.count(), 30);

  EXPECT_EQ(error("spool_dir: /s\ngpio: {backend: libgpiod, button: b, trigger_front: f}\n"),
            "booth.yaml:2: gpio.trigger_side is required by the libgpiod backend (a line name or "
            "offset)");
  EXPECT_EQ(error("spool_dir: /s\ngpio: {backend: libgpiod, button: 3, trigger_front: f, "
                  "trigger_side: s}\n"),
            "booth.yaml:2: gpio.button: an offset needs gpio.chip (or give the line's name)");
  EXPECT_NE(error("spool_dir: /s\ncameras: {backend: libcamera, lock_exposure: maybe}\n")
                .find("booth.yaml:2: cameras.lock_exposure"),
            std::string::npos);
  EXPECT_EQ(error("spool_dir: /s\ncameras: {backend: libcamera, buffers: 1}\n"),
            "booth.yaml:2: cameras.buffers must be 2 … 16 (drivers stream only with 2)");
}

TEST(DaemonParametersTest, SetsOneKeyAndTheResultValidatesLikeTheFile) {
  const std::string base = "spool_dir: /s\nscan: {countdown_ms: 100}\n";
  std::string text = setParameter(base, "segmentation.chroma_threshold", "9.5");
  DaemonConfig c = parseConfig(text, "p");
  EXPECT_FLOAT_EQ(c.session.pipeline.segmentation.chroma_threshold, 9.5f);
  EXPECT_EQ(c.session.countdown.count(), 100);  // the rest stays
  text = setParameter(text, "scan.countdown_ms", "250");
  EXPECT_EQ(parseConfig(text, "p").session.countdown.count(), 250);
  text = setParameter(text, "gpio.presses_ms", "[10, 20]");
  EXPECT_EQ(parseConfig(text, "p").script_presses_ms, (std::vector<int>{10, 20}));
  // A bad value or key is found by the same validation as the file's.
  EXPECT_THROW(parseConfig(setParameter(base, "segmentation.chroma_threshold", "banana"), "p"),
               ConfigError);
  EXPECT_THROW(parseConfig(setParameter(base, "segmentation.chroma_treshold", "9"), "p"),
               ConfigError);
  EXPECT_THROW(setParameter(base, "uplink.host", "elsewhere"), ConfigError);
  EXPECT_THROW(setParameter(base, "spool_dir", "/tmp"), ConfigError);
  EXPECT_THROW(setParameter(base, "scan..countdown_ms", "1"), ConfigError);
  EXPECT_THROW(setParameter(base, "scan.countdown_ms.x", "1"), ConfigError);
  EXPECT_THROW(setParameter(base, "scan.countdown_ms", "[unclosed"), ConfigError);
}

}  // namespace
}  // namespace bodybooth::daemon
