#include "host/server/config.hpp"

namespace bodybooth::server {

ServerConfig parseServerConfig(const std::string& text, const std::string& origin) {
  config::YamlReader r(origin);
  ServerConfig c;
  r.section(r.parse(text), "", [&](config::Section& root) {
    root.get("host_id", c.host_id);
    root.get("listen", c.listen_address);
    root.port("port", c.port, true);
    auto file = [&](const char* key, std::filesystem::path& out) {
      std::string v;
      root.get(key, v);
      out = v;
    };
    file("port_file", c.port_file);
    file("store_dir", c.store_dir);
    file("cameras", c.cameras);
    file("control_socket", c.control_socket);
    if (c.store_dir.empty())
      r.fail("store_dir is required");
    const bool tls = root.section("tls", [&](config::Section& t) {
      t.requiredPath("ca", c.tls.ca);
      t.requiredPath("cert", c.tls.cert);
      t.requiredPath("key", c.tls.key);
      std::string crl;
      t.get("crl", crl);
      c.tls.crl = crl;
    });
    if (!tls)
      r.fail("tls is required (ca, cert, key; see `bodybooth-certs`)");
    root.get("workers", c.workers);
    if (c.workers < 0 || c.workers > 64)
      root.fail("workers", "workers must be 0 (store only) … 64");
    if (c.cameras.empty() && c.workers > 0)
      r.fail(
          "cameras is required to reconstruct (the camera file from `bodybooth-host calibrate`)");
    root.get("textured", c.textured);
    root.millis("idle_timeout_ms", c.idle_timeout);
    if (c.idle_timeout.count() < 100)
      root.fail("idle_timeout_ms", "idle_timeout_ms must be at least 100");
    root.get("exit_after_scans", c.exit_after_scans);
    if (c.exit_after_scans < 0)
      root.fail("exit_after_scans", "exit_after_scans must be 0 (serve) or a positive count");
    root.get("max_connections", c.max_connections);
    if (c.max_connections < 1)
      root.fail("max_connections", "max_connections must be at least 1");
    root.get("max_connections_per_address", c.max_connections_per_address);
    if (c.max_connections_per_address < 1 || c.max_connections_per_address > c.max_connections)
      root.fail("max_connections_per_address",
                "max_connections_per_address must be 1 … max_connections");
    root.section("retention", [&](config::Section& s) {
      s.get("raw_after_model", c.retention.raw_after_model);
      for (auto [key, days] : {std::pair{"raw_days", &c.retention.raw_days},
                               std::pair{"colour_days", &c.retention.colour_days},
                               std::pair{"scan_days", &c.retention.scan_days}}) {
        s.get(key, *days);
        if (*days < 0)
          s.fail(key, std::string(key) + " must be 0 (kept) or a number of days");
      }
      s.millis("sweep_interval_ms", c.sweep_interval);
      if (c.sweep_interval.count() < 100)
        s.fail("sweep_interval_ms", "sweep_interval_ms must be at least 100");
    });
    root.section("web", [&](config::Section& w) {
      c.web.enabled = true;
      w.get("listen", c.web.listen_address);
      w.port("port", c.web.port, true);
      for (auto [key, out] :
           {std::pair{"port_file", &c.web.port_file}, std::pair{"users", &c.web.users},
            std::pair{"assets", &c.web.assets}}) {
        std::string v;
        w.get(key, v);
        *out = v;
      }
      w.millis("session_idle_ms", c.web.session_idle);
      if (c.web.session_idle.count() < 1000)
        w.fail("session_idle_ms", "session_idle_ms must be at least 1000");
      w.get("max_connections", c.web.max_connections);
      if (c.web.max_connections < 1)
        w.fail("max_connections", "max_connections must be at least 1");
      boost::system::error_code ec;
      link::asio::ip::make_address(c.web.listen_address, ec);
      if (ec)
        w.fail("listen", "listen \"" + c.web.listen_address + "\" is not an IP address");
    });
    root.millis("retry_first_ms", c.retry_first);
    if (c.retry_first.count() < 10)
      root.fail("retry_first_ms", "retry_first_ms must be at least 10");
    root.millis("retry_max_ms", c.retry_max);
    if (c.retry_max < c.retry_first)
      root.fail("retry_max_ms", "retry_max_ms must be at least retry_first_ms");
    boost::system::error_code ec;
    link::asio::ip::make_address(c.listen_address, ec);
    if (ec)
      root.fail("listen", "listen \"" + c.listen_address + "\" is not an IP address");
  });
  return c;
}

ServerConfig loadServerConfig(const std::filesystem::path& path) {
  return parseServerConfig(config::readConfigFile(path), path.string());
}

}  // namespace bodybooth::server
