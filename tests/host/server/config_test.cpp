// `bodybooth-host serve`'s configuration: the shipped, commented file is valid; mistakes are
// named with the file, the line and the key.
#include "host/server/config.hpp"

#include <gtest/gtest.h>

namespace bodybooth::server {
namespace {

const std::string kMinimal =
    "store_dir: /s\ncameras: /c.json\ntls: {ca: /ca, cert: /h.crt, key: /h.key}\n";

std::string error(const std::string& yaml) {
  try {
    parseServerConfig(yaml, "host.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ServerConfigTest, TheShippedFileIsValid) {
  const ServerConfig c = loadServerConfig(std::string(BODYBOOTH_SYSTEMD_DIR) + "/host.yaml");
  EXPECT_EQ(c.host_id, "host-1");
  EXPECT_EQ(c.port, 7410);
  EXPECT_EQ(c.store_dir, "/var/lib/bodybooth-host/store");
  EXPECT_EQ(c.tls.ca, "/etc/bodybooth/pki/ca.crt");
  EXPECT_EQ(c.control_socket, "/run/bodybooth/host.sock");
  EXPECT_EQ(c.workers, 2);
  EXPECT_TRUE(c.web.enabled);
  EXPECT_EQ(c.web.port, 7443);
  EXPECT_EQ(c.web.assets, "");  // the installed pages
}

TEST(ServerConfigTest, ValuesAreRead) {
  const ServerConfig c =
      parseServerConfig(kMinimal + "listen: '::1'\nport: 0\nworkers: 3\ntextured: false\n", "x");
  EXPECT_EQ(c.listen_address, "::1");
  EXPECT_EQ(c.port, 0);
  EXPECT_EQ(c.workers, 3);
  EXPECT_FALSE(c.textured);
  EXPECT_EQ(c.tls.key, "/h.key");
}

TEST(ServerConfigTest, TheConsoleRunsOnlyWithAWebSection) {
  EXPECT_FALSE(parseServerConfig(kMinimal, "x").web.enabled);
  const ServerConfig c =
      parseServerConfig(kMinimal +
                            "web: {listen: '::1', port: 0, port_file: /run/web.port, users: /u, "
                            "assets: /a, session_idle_ms: 60000}\n",
                        "x");
  EXPECT_TRUE(c.web.enabled);
  EXPECT_EQ(c.web.listen_address, "::1");
  EXPECT_EQ(c.web.port, 0);
  EXPECT_EQ(c.web.port_file, "/run/web.port");
  EXPECT_EQ(c.web.users, "/u");
  EXPECT_EQ(c.web.assets, "/a");
  EXPECT_EQ(c.web.session_idle, std::chrono::minutes(1));
  EXPECT_EQ(parseServerConfig(kMinimal + "web: {}\n", "x").web.port, 7443);
  EXPECT_EQ(error(kMinimal + "web: {listen: anywhere}\n"),
            "host.yaml:4: listen \"anywhere\" is not an IP address");
  EXPECT_EQ(error(kMinimal + "web: {prot: 1}\n"), "host.yaml:4: unknown key \"web.prot\"");
}

TEST(ServerConfigTest, MistakesAreNamedWithTheirLine) {
  EXPECT_EQ(error(kMinimal + "wokers: 2\n"), "host.yaml:4: unknown key \"wokers\"");
  EXPECT_EQ(error(kMinimal + "port: 70000\n"), "host.yaml:4: port 70000 is not a TCP port");
  EXPECT_EQ(error(kMinimal + "listen: everywhere\n"),
            "host.yaml:4: listen \"everywhere\" is not an IP address");
  EXPECT_EQ(error(kMinimal + "workers: -1\n"), "host.yaml:4: workers must be 0 (store only) … 64");
  EXPECT_EQ(error("cameras: /c\ntls: {ca: a, cert: b, key: c}\n"),
            "host.yaml: store_dir is required");
  EXPECT_EQ(error("store_dir: /s\ncameras: /c\ntls: {ca: a, cert: b}\n"),
            "host.yaml:3: tls.key is required");
  EXPECT_EQ(error("store_dir: /s\ncameras: /c\n"),
            "host.yaml: tls is required (ca, cert, key; see `bodybooth-certs`)");
  EXPECT_THROW(loadServerConfig("/nonexistent.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace bodybooth::server
