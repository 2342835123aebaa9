// One TLS connection of the link, on a single-threaded io_context: a reader that decodes
// frames and hands each to a callback, a writer that sends queued frames in order, and a
// watchdog that closes the connection when nothing arrived for `idle_timeout` (heartbeats
// keep a healthy link busy) or the TLS handshake takes longer than that.
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/awaitable.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "common/link/tls.hpp"
#include "common/wire/frame.hpp"

namespace bodybooth::link {

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  using OnFrame = std::function<void(wire::v1::Frame&)>;

  Connection(TlsStream stream, wire::Limits limits, std::chrono::milliseconds idle_timeout);

  // Handshakes, then reads until the connection ends; throws nothing. Frames are handed to
  // `on_frame`, which may call send() and close(). Returns the reason it ended.
  asio::awaitable<std::string> run(asio::ssl::stream_base::handshake_type side, OnFrame on_frame);

  // Queues a frame (in order). Frames queued before the handshake go out after it.
  void send(const wire::v1::Frame& frame);
  // Sends an Error frame with `reason` (best effort) and closes.
  void fail(const std::string& reason);
  void close(const std::string& reason);

  // The limits of the frames read from now on (a server allows large frames only once the
  // peer has said who it is).
  void setLimits(const wire::Limits& limits) { limits_ = limits; }

  bool open() const { return open_; }
  TlsStream& stream() { return stream_; }
  const std::string& peer() const { return peer_; }  // the certificate's CN, after handshake
  const std::string& endReason() const { return end_reason_; }

 private:
  asio::awaitable<void> writer();
  asio::awaitable<void> watchdog();
  void touch();

  TlsStream stream_;
  wire::Limits limits_;
  std::chrono::milliseconds idle_timeout_;
  asio::steady_timer deadline_;
  asio::steady_timer wake_writer_;
  asio::steady_timer closed_;  // cancelled by close()
  std::deque<std::string> outbox_;
  bool open_ = true;
  bool handshaken_ = false;
  bool close_after_flush_ = false;
  std::string peer_;
  std::string end_reason_;
};

}  // namespace bodybooth::link
