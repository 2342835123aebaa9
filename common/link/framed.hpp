// One frame read from, or written to, any Asio byte stream (a TLS stream, a local socket).
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <algorithm>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <vector>

#include "common/wire/frame.hpp"

namespace bodybooth::link {

// Throws wire::WireError for a bad frame, boost::system::system_error for the stream. The
// body's memory is reserved for the length the header claims but touched (made resident) only
// as the bytes arrive, a mebibyte at a time: a peer that announces a large frame and sends
// little costs little.
template <typename Stream>
boost::asio::awaitable<wire::v1::Frame> readFrame(Stream& stream, const wire::Limits& limits) {
  constexpr size_t kChunk = 1u << 20;
  wire::Header header;
  co_await boost::asio::async_read(stream, boost::asio::buffer(header), boost::asio::use_awaitable);
  const size_t length = wire::decodeHeader(header, limits);
  std::vector<uint8_t> body;
  body.reserve(length);
  while (body.size() < length) {
    const size_t have = body.size();
    body.resize(std::min(length, have + kChunk));
    co_await boost::asio::async_read(stream,
                                     boost::asio::buffer(body.data() + have, body.size() - have),
                                     boost::asio::use_awaitable);
  }
  co_return wire::decodeBody(body);
}

template <typename Stream>
boost::asio::awaitable<void> writeFrame(Stream& stream, const wire::v1::Frame& frame,
                                        const wire::Limits& limits) {
  const std::string bytes = wire::encodeFrame(frame, limits);
  co_await boost::asio::async_write(stream, boost::asio::buffer(bytes), boost::asio::use_awaitable);
}

}  // namespace bodybooth::link
