#include "host/server/config.hpp"

namespace bodybooth::server {

ServerConfig parseServerConfig(const std::string& text, const std::string& origin) {
  config::YamlReader r(origin);
  const YAML::Node root = r.parse(text);
  r.only(root, "",
         {"host_id", "listen", "port", "port_file", "store_dir", "cameras", "tls", "workers",
          "textured", "control_socket", "idle_timeout_ms", "exit_after_scans"});
  ServerConfig c;
  r.get(root, "host_id", "host_id", c.host_id);
  r.get(root, "listen", "listen", c.listen_address);
  r.port(root, "port", "port", c.port, true);
  auto file = [&](const char* key, std::filesystem::path& out) {
    std::string v;
    r.get(root, key, key, v);
    out = v;
  };
  file("port_file", c.port_file);
  file("store_dir", c.store_dir);
  file("cameras", c.cameras);
  file("control_socket", c.control_socket);
  if (c.store_dir.empty())
    r.fail("store_dir is required");
  const YAML::Node tls = root["tls"];
  if (!tls)
    r.fail("tls is required (ca, cert, key; see `bodybooth-certs`)");
  r.only(tls, "tls", {"ca", "cert", "key"});
  for (auto [key, out] : {std::pair{"ca", &c.tls.ca}, {"cert", &c.tls.cert}, {"key", &c.tls.key}}) {
    std::string v;
    r.get(tls, key, std::string("tls.") + key, v);
    if (v.empty())
      r.fail(tls, std::string("tls.") + key + " is required");
    *out = v;
  }
  r.get(root, "workers", "workers", c.workers);
  if (c.workers < 0 || c.workers > 64)
    r.fail(root["workers"], "workers must be 0 (store only) … 64");
  if (c.cameras.empty() && c.workers > 0)
    r.fail("cameras is required to reconstruct (the camera file from `bodybooth-host calibrate`)");
  r.get(root, "textured", "textured", c.textured);
  r.millis(root, "idle_timeout_ms", "idle_timeout_ms", c.idle_timeout);
  if (c.idle_timeout.count() < 100)
    r.fail(root["idle_timeout_ms"], "idle_timeout_ms must be at least 100");
  r.get(root, "exit_after_scans", "exit_after_scans", c.exit_after_scans);
  if (c.exit_after_scans < 0)
    r.fail(root["exit_after_scans"], "exit_after_scans must be 0 (serve) or a positive count");
  boost::system::error_code ec;
  link::asio::ip::make_address(c.listen_address, ec);
  if (ec)
    r.fail(root["listen"], "listen \"" + c.listen_address + "\" is not an IP address");
  return c;
}

ServerConfig loadServerConfig(const std::filesystem::path& path) {
  return parseServerConfig(config::readConfigFile(path), path.string());
}

}  // namespace bodybooth::server
