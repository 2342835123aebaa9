// `bodybooth-host serve`: accepts booths over TLS with mutual certificates, stores each scan
// package they upload (acknowledging only once it is durable), and reconstructs new scans
// in a pool of workers, recording each one's status in the store's index. One io thread
// serves every booth; storing and reconstructing run on their own threads, so a slow disk or
// a long reconstruction never stalls another booth's link.
#pragma once

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/thread_pool.hpp>

#include "common/camera/camera.hpp"
#include "common/link/connection.hpp"
#include "host/pipeline/reconstruct_scan.hpp"
#include "host/server/config.hpp"
#include "host/server/store.hpp"
#include "host/server/tracking_log.hpp"

namespace bodybooth::server {

namespace asio = boost::asio;

class Server {
 public:
  // Binds the listening socket and loads the cameras and TLS files; throws naming what is
  // wrong. Nothing is served until run().
  Server(ServerConfig config, ScanStore& store);
  ~Server();

  void run();   // until stop() (or exit_after_scans reconstructions)
  void stop();  // thread-safe and signal-safe to call from another thread
  // Reads the TLS files again (a new revocation list, a renewed certificate) for the links
  // from now on, and closes the links of booths the new list revokes. Thread-safe; a file
  // that cannot be read keeps the running ones and is logged.
  void reload();
  uint16_t port() const { return port_; }
  uint16_t webPort() const;  // the console's, 0 when it has none

 private:
  struct Booth;
  void reloadTls();
  asio::awaitable<void> sweepLoop();
  asio::awaitable<void> accept();
  asio::awaitable<void> serve(std::shared_ptr<link::Connection> conn);
  void onFrame(const std::shared_ptr<Booth>& booth, wire::v1::Frame& frame);
  asio::awaitable<void> store(std::shared_ptr<Booth> booth, wire::v1::ScanPackage package);
  void reconstructLoop();
  void tellBooth(const std::string& booth_id, const std::string& scan_id,
                 const pipeline::ScanReport& report);
  void pause(std::chrono::milliseconds wait);  // a worker's wait, cut short by stop()
  asio::awaitable<void> acceptControl();
  asio::awaitable<void> serveControl(asio::local::stream_protocol::socket socket);
  // Waits for the booth's reply at most `limit` (by default as long as the request takes).
  asio::awaitable<wire::v1::ControlReply> relay(const wire::v1::BoothRequest& request,
                                                std::optional<std::chrono::seconds> limit = {});
  class ConsoleBooths;

  // A booth request relayed from the control socket, waiting for the booth's reply.
  struct PendingReply {
    std::string booth_id;
    asio::steady_timer* answered;  // cancelled when the reply (or the booth's end) comes
    std::optional<wire::v1::Reply> reply;
    std::unique_ptr<TrackingLog> tracking;  // a tracking run's angles, as they arrive
    bool extended = false;                  // a tracked frame moved the deadline
  };

  ServerConfig config_;
  ScanStore& store_;
  std::map<std::string, camera::Camera> cameras_;
  std::string calibration_id_;  // the cameras' (camera::readCalibrationId)
  asio::io_context io_;
  asio::ssl::context tls_;
  asio::ip::tcp::acceptor acceptor_;
  asio::thread_pool store_pool_;
  std::chrono::milliseconds store_retry_;  // a booth's wait when its package cannot be stored
  uint16_t port_ = 0;
  std::map<std::string, std::shared_ptr<Booth>> booths_;  // by booth id (io thread only)
  int connections_ = 0;                                   // open booth links (io thread only)
  std::map<std::string, int> per_address_;                // of them, by peer address
  std::optional<asio::local::stream_protocol::acceptor> control_;
  std::map<uint64_t, PendingReply*> pending_;  // by request id (io thread only)
  uint64_t next_request_ = 0;

  std::unique_ptr<ConsoleBooths> console_booths_;
  std::unique_ptr<web::Console> console_;  // before io_ goes: its links run on io_

  std::vector<std::thread> workers_;
  std::mutex work_mutex_;
  std::condition_variable work_ready_;
  uint64_t work_signals_ = 0;  // scans stored, under work_mutex_
  std::atomic<bool> stopping_{false};
  std::atomic<int> finished_{0};
};

}  // namespace bodybooth::server
