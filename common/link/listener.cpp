#include "common/link/listener.hpp"

#include <fstream>
#include <stdexcept>

namespace bodybooth::link {

uint16_t listen(boost::asio::ip::tcp::acceptor& acceptor, const boost::asio::ip::address& address,
                uint16_t port, const std::filesystem::path& port_file, const std::string& what) {
  const boost::asio::ip::tcp::endpoint endpoint(address, port);
  try {
    acceptor.open(endpoint.protocol());
    acceptor.set_option(boost::asio::socket_base::reuse_address(true));
    acceptor.bind(endpoint);
    acceptor.listen();
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error(what + ": cannot listen on " + address.to_string() + ":" +
                             std::to_string(port) + ": " + e.code().message());
  }
  const uint16_t bound = acceptor.local_endpoint().port();
  if (!port_file.empty())
    std::ofstream(port_file) << bound << "\n";
  return bound;
}

}  // namespace bodybooth::link
