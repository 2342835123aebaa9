// bodyboothd's configuration: the shipped, commented file is valid; every mistake names the
// file, the line and the key.
#include "appliance/daemon/config.hpp"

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
  EXPECT_EQ(error("spool_dir: /s\nscan: {max_retries: many}\n"),
            "booth.yaml:2: scan.max_retries: \"many\" is not a valid value");
  EXPECT_NE(error("spool_dir: /s\nscan: {max_retries: -1}\n").find("max_retries must be in"),
            std::string::npos);
  EXPECT_NE(error("cameras: {backend: replay, replay_dir: /r}\n").find("spool_dir is not set"),
            std::string::npos);
  EXPECT_NE(error("spool_dir: /s\ncameras: {backend: libcamera}\n")
                .find("booth.yaml:2: cameras.backend \"libcamera\""),
            std::string::npos);
  EXPECT_NE(error("spool_dir: /s\ncameras: {backend: replay}\n").find("replay_dir is required"),
            std::string::npos);
  EXPECT_NE(error("spool_dir: [unclosed\n").find("booth.yaml:"), std::string::npos);
  EXPECT_EQ(error(""), "booth.yaml: the file is empty");
  EXPECT_THROW(loadConfig("/nonexistent.yaml"), ConfigError);
}

}  // namespace
}  // namespace bodybooth::daemon
