// The booth's store-and-forward uplink to the host (DESIGN.md "Data flow"). Scan packages
// wait in the spool directory, complete ones under their scan id (the session renames them
// into place); the uplink sends the oldest, waits for the host's acknowledgement and only
// then deletes it, so a scan survives any crash or lost connection and is sent again until
// the host has it (the host stores each scan id once). A package the host rejects as
// invalid is moved to spool/rejected/ with the reason beside it; one the host cannot store now
// waits as long as the host says, and the waits between deliveries of a package double
// across connections until one is acknowledged.
//
// The link is TLS with mutual certificates; it reconnects with exponential backoff (with
// jitter) and sends heartbeats, and drops a host that stays silent. Requests from the host
// (status, parameters, refresh, scan) go to a handler, which answers when it can.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "common/link/tls.hpp"
#include "common/wire/frame.hpp"

namespace bodybooth::uplink {

struct UplinkConfig {
  std::string host;  // name or address of the host server
  uint16_t port = 7410;
  link::TlsFiles tls;
  std::string booth_id;  // must equal the CN of tls.cert
  std::filesystem::path spool_dir;
  std::chrono::milliseconds heartbeat{5000};
  std::chrono::milliseconds idle_timeout{15000};  // host silent this long: reconnect
  std::chrono::milliseconds ack_timeout{60000};   // a package unacknowledged this long: reconnect
  std::chrono::milliseconds backoff_min{250};
  std::chrono::milliseconds backoff_max{30000};
  void check() const;  // throws std::invalid_argument naming the field
  bool operator==(const UplinkConfig&) const = default;
};

// How a request from the host is answered: `reply` ends it; `send` sends a frame on the way
// (a tracking run's TrackedFrame, as each is measured). Both may be called later and from any
// thread; what a lost link cannot carry is dropped.
struct Responder {
  std::function<void(wire::v1::Reply)> reply;
  std::function<void(wire::v1::Frame)> send;
};
using RequestHandler = std::function<void(const wire::v1::Request&, Responder)>;

struct UplinkStats {
  bool connected = false;
  int connections = 0;  // handshakes that succeeded
  int uploaded = 0;     // packages acknowledged
  int rejected = 0;
  int deferred = 0;  // deliveries the host deferred or the link lost before their acknowledgement
  std::string last_error;
};

class Uplink {
 public:
  // Throws link::TlsError for unreadable certificates and std::invalid_argument for a bad
  // configuration; starts no thread.
  Uplink(UplinkConfig config, RequestHandler handler);
  ~Uplink();
  Uplink(const Uplink&) = delete;
  Uplink& operator=(const Uplink&) = delete;

  void start();  // the uplink's own thread
  void stop();   // waits for the thread; the spool keeps what was not acknowledged
  void wake();   // a package was spooled: send it now rather than at the next poll
  // The booth's status as the host should see it: sent now when connected, and again after
  // every reconnection (the host's console shows it live). Thread-safe.
  void setStatus(wire::v1::Status status);
  // Called, on the uplink's thread, with each result the host sends back (the subject's
  // screen shows it). Set before start().
  void onResult(std::function<void(wire::v1::ScanResult)> handler);
  UplinkStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A spooled package sealed to the host (common/seal): SPOOL/<scan id>.sealed.
inline constexpr std::string_view kSealedSuffix = ".sealed";

// The complete packages waiting in a spool directory (scan directories and sealed files),
// oldest first.
std::vector<std::filesystem::path> spooledPackages(const std::filesystem::path& spool_dir);

}  // namespace bodybooth::uplink
