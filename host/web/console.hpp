// The operator's console: HTTPS (the host's certificate; no client certificate asked) on
// the server's io thread, serving the JSON API under /api/v1 and the pages at /. Docs:
// docs/console.md (the contract) and docs/operators-guide.md.
//
// Who may do what: a session (POST /api/v1/session) is a random 256-bit cookie, HttpOnly,
// Secure and SameSite=Strict, that ends after `session_idle` without a request or 12 h after
// login. Every /api/v1 route but the login needs one (401 without); reading needs the
// viewer role, starting scans and setting a booth's parameters the operator role, erasing a
// scan the admin role (403 without). Every state-changing call must carry the session's
// CSRF token in X-CSRF-Token and, when the browser sends an Origin, come from the console's
// own origin; the login must be JSON (a cross-site form cannot send it). Failed logins are
// counted per address and per user name: after five, each further one locks that key out for
// twice as long as the last (1 s, 2 s, … up to 15 min), answered 429 with Retry-After.
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/link/tls.hpp"
#include "common/wire/frame.hpp"
#include "host/server/store.hpp"

namespace bodybooth::web {

namespace asio = boost::asio;

// host.yaml `web:`; the console runs only when the section is there.
struct WebConfig {
  bool enabled = false;
  std::string listen_address = "127.0.0.1";
  uint16_t port = 7443;             // 0 = any free port (tests; see port_file)
  std::filesystem::path port_file;  // the bound port is written here when set
  std::filesystem::path users;      // the users file (users.hpp); "" = <store_dir>/users
  std::filesystem::path assets;     // the pages; "" = the installed ones
  std::filesystem::path cameras;    // the server's camera file (not in `web:`: the server's own)
  std::chrono::milliseconds session_idle{30 * 60 * 1000};
  int max_connections = 64;  // browsers' connections open at once (more are closed at once)
  bool operator==(const WebConfig&) const = default;
};

// What the console asks of the running server about its booths; called on the io thread.
class Booths {
 public:
  virtual ~Booths() = default;
  virtual std::vector<std::string> online() = 0;
  // What an online booth last pushed of its status (nothing from a booth that does not).
  virtual std::optional<wire::v1::Status> status(const std::string& booth_id) = 0;
  // Relays a request to a connected booth and waits at most `limit` for its reply.
  virtual asio::awaitable<wire::v1::ControlReply> request(wire::v1::BoothRequest request,
                                                          std::chrono::seconds limit) = 0;
};

class Console {
 public:
  // Binds the port (throws naming the address and why not); serves from start() on.
  Console(asio::io_context& io, const WebConfig& config, const link::TlsFiles& tls,
          server::ScanStore& store, Booths& booths);
  ~Console();
  void start();
  uint16_t port() const;
  // A booth connected, went away or pushed a new status: the pages that follow the booths
  // (GET /api/v1/events) are told. Call on the io thread.
  void boothsChanged();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace bodybooth::web
