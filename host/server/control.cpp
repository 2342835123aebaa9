#include "host/server/control.hpp"

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/use_future.hpp>

#include "common/link/framed.hpp"

namespace bodybooth::server {
namespace asio = boost::asio;
namespace v1 = wire::v1;

v1::ControlReply control(const std::filesystem::path& socket, const v1::ControlRequest& request,
                         std::chrono::seconds timeout) {
  asio::io_context io;
  asio::local::stream_protocol::socket s(io);
  boost::system::error_code ec;
  s.connect(asio::local::stream_protocol::endpoint(socket.string()), ec);
  if (ec)
    throw std::runtime_error(socket.string() + ": cannot reach the host server (" + ec.message() +
                             "); is `bodybooth-host serve` running?");
  v1::Frame frame;
  *frame.mutable_control_request() = request;
  auto exchange = [&]() -> asio::awaitable<v1::Frame> {
    co_await link::writeFrame(s, frame, {});
    co_return co_await link::readFrame(s, {});
  };
  auto reply = asio::co_spawn(io, exchange(), asio::use_future);
  io.run_for(timeout);
  if (reply.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    throw std::runtime_error(socket.string() + ": no answer from the host server within " +
                             std::to_string(timeout.count()) + " s");
  try {
    v1::Frame answer = reply.get();
    if (!answer.has_control_reply())
      throw std::runtime_error("the host server answered with a " +
                               std::string(wire::kindOf(answer)) + " frame");
    return answer.control_reply();
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error(socket.string() + ": " + e.code().message());
  }
}

}  // namespace bodybooth::server
