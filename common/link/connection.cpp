#include "common/link/connection.hpp"

#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <vector>

#include "common/link/framed.hpp"

namespace bodybooth::link {

using asio::use_awaitable;

Connection::Connection(TlsStream stream, wire::Limits limits,
                       std::chrono::milliseconds idle_timeout)
    : stream_(std::move(stream)),
      limits_(limits),
      idle_timeout_(idle_timeout),
      deadline_(stream_.get_executor()),
      wake_writer_(stream_.get_executor()),
      closed_(stream_.get_executor()) {
  touch();
  wake_writer_.expires_at(asio::steady_timer::time_point::max());
  closed_.expires_at(asio::steady_timer::time_point::max());
}

void Connection::touch() {
  deadline_.expires_after(idle_timeout_);
}

asio::awaitable<std::string> Connection::run(asio::ssl::stream_base::handshake_type side,
                                             OnFrame on_frame) {
  auto self = shared_from_this();
  asio::co_spawn(stream_.get_executor(), watchdog(), asio::detached);
  try {
    co_await stream_.async_handshake(side, use_awaitable);
    handshaken_ = true;
    peer_ = peerCommonName(stream_);
    touch();
    asio::co_spawn(stream_.get_executor(), writer(), asio::detached);
    while (open_) {
      wire::v1::Frame frame = co_await readFrame(stream_, limits_);
      touch();
      if (open_)
        on_frame(frame);
    }
  } catch (const wire::WireError& e) {
    fail(e.what());
  } catch (const boost::system::system_error& e) {
    std::string why = e.code() == asio::error::eof || e.code() == asio::ssl::error::stream_truncated
                          ? "closed by the peer"
                          : e.code().message();
    // Why the peer's certificate was refused (revoked, expired, another CA).
    const long verified = SSL_get_verify_result(stream_.native_handle());
    if (!handshaken_ && verified != X509_V_OK)
      why += std::string(" (") + X509_verify_cert_error_string(verified) + ")";
    close(why);
  }
  // A last Error frame is flushed by the writer, which then closes (the watchdog bounds it).
  if (open_ && close_after_flush_) {
    boost::system::error_code ignored;
    co_await closed_.async_wait(asio::redirect_error(use_awaitable, ignored));
  }
  close(end_reason_.empty() ? "closed" : end_reason_);
  co_return end_reason_;
}

void Connection::send(const wire::v1::Frame& frame) {
  if (!open_)
    return;
  outbox_.push_back(wire::encodeFrame(frame, limits_));
  wake_writer_.cancel();
}

void Connection::fail(const std::string& reason) {
  if (!open_)
    return;
  if (end_reason_.empty())
    end_reason_ = reason;
  if (handshaken_) {
    wire::v1::Frame f;
    f.mutable_error()->set_reason(reason.substr(0, 500));
    outbox_.push_back(wire::encodeFrame(f, limits_));
    close_after_flush_ = true;
    wake_writer_.cancel();
    return;
  }
  close(reason);
}

void Connection::close(const std::string& reason) {
  if (end_reason_.empty())
    end_reason_ = reason;
  if (!open_)
    return;
  open_ = false;
  boost::system::error_code ignored;
  stream_.lowest_layer().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  stream_.lowest_layer().close(ignored);
  deadline_.cancel();
  wake_writer_.cancel();
  closed_.cancel();
}

asio::awaitable<void> Connection::writer() {
  auto self = shared_from_this();
  try {
    while (open_) {
      if (outbox_.empty()) {
        if (close_after_flush_) {
          close(end_reason_);
          break;
        }
        boost::system::error_code ignored;
        co_await wake_writer_.async_wait(asio::redirect_error(use_awaitable, ignored));
        wake_writer_.expires_at(asio::steady_timer::time_point::max());
        continue;
      }
      co_await asio::async_write(stream_, asio::buffer(outbox_.front()), use_awaitable);
      outbox_.pop_front();
    }
  } catch (const boost::system::system_error& e) {
    close(e.code().message());
  }
}

asio::awaitable<void> Connection::watchdog() {
  auto self = shared_from_this();
  while (open_) {
    boost::system::error_code ec;
    co_await deadline_.async_wait(asio::redirect_error(use_awaitable, ec));
    if (!open_)
      break;
    if (deadline_.expiry() <= asio::steady_timer::clock_type::now())
      close(handshaken_ ? "no frame for " + std::to_string(idle_timeout_.count()) + " ms"
                        : "TLS handshake timed out");
  }
}

}  // namespace bodybooth::link
