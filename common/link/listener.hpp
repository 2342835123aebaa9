// A listening TCP socket for the product's servers (the host's booth link and console, the
// booth's subject screen), opened the same way for each.
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

namespace bodybooth::link {

// Opens `acceptor` on address:port (0: any free port) with SO_REUSEADDR and, when `port_file`
// is set, writes the port it got there. Returns that port; throws std::runtime_error
// "<what>: cannot listen on <address>:<port>: <why>".
uint16_t listen(boost::asio::ip::tcp::acceptor& acceptor, const boost::asio::ip::address& address,
                uint16_t port, const std::filesystem::path& port_file, const std::string& what);

}  // namespace bodybooth::link
