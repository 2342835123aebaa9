// One frame read from, or written to, any Asio byte stream (a TLS stream, a local socket).
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/awaitable.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <vector>

#include "common/wire/frame.hpp"

namespace bodybooth::link {

// Throws wire::WireError for a bad frame, boost::system::system_error for the stream.
template <typename Stream>
boost::asio::awaitable<wire::v1::Frame> readFrame(Stream& stream, const wire::Limits& limits) {
  wire::Header header;
  co_await boost::asio::async_read(stream, boost::asio::buffer(header), boost::asio::use_awaitable);
  std::vector<uint8_t> body(wire::decodeHeader(header, limits));
  co_await boost::asio::async_read(stream, boost::asio::buffer(body), boost::asio::use_awaitable);
  co_return wire::decodeBody(body);
}

template <typename Stream>
boost::asio::awaitable<void> writeFrame(Stream& stream, const wire::v1::Frame& frame,
                                        const wire::Limits& limits) {
  const std::string bytes = wire::encodeFrame(frame, limits);
  co_await boost::asio::async_write(stream, boost::asio::buffer(bytes), boost::asio::use_awaitable);
}

}  // namespace bodybooth::link
