// `bodybooth-host serve`'s configuration: a commented YAML file (host/server/host.yaml is the
// documented default), checked on load; every error names the file, the line and the key.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

#include "common/config/yaml_reader.hpp"
#include "common/link/tls.hpp"
#include "host/server/store.hpp"
#include "host/web/console.hpp"

namespace bodybooth::server {

namespace asio = boost::asio;

struct ServerConfig {
  std::string host_id = "host";
  std::string listen_address = "0.0.0.0";
  uint16_t port = 7410;                           // 0 = any free port (tests; see port_file)
  std::filesystem::path port_file;                // the bound port is written here when set
  std::filesystem::path store_dir;                // the scan store (required)
  std::filesystem::path cameras;                  // camera file from `calibrate` (required)
  link::TlsFiles tls;                             // required
  int workers = 1;                                // scans reconstructed in parallel
  bool textured = true;                           // texture-map scans that carry colour images
  std::filesystem::path control_socket;           // local control socket ("" = none)
  std::chrono::milliseconds idle_timeout{15000};  // a booth silent this long is dropped
  // Booth links open at once, in all and from one address (more are refused at once, before
  // any TLS): a stranger cannot make the host hold more than that many connections' memory.
  int max_connections = 256;
  int max_connections_per_address = 16;
  int exit_after_scans = 0;  // 0 = serve until stopped; N = stop after N reconstructions
  // A scan whose reconstruction met a fault of the host's (storage, memory) is tried again
  // after retry_first, the wait doubling per attempt up to retry_max; a booth whose package
  // cannot be stored is told to come back after the same waits.
  std::chrono::milliseconds retry_first{5000};
  std::chrono::milliseconds retry_max{600000};
  Retention retention;                                // what the store keeps, how long
  std::chrono::milliseconds sweep_interval{3600000};  // how often retention is applied
  web::WebConfig web;                                 // the operator's console (`web:`)
};

ServerConfig parseServerConfig(const std::string& yaml, const std::string& origin);
ServerConfig loadServerConfig(const std::filesystem::path& path);

}  // namespace bodybooth::server
