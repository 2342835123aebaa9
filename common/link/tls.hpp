// TLS for the appliance ↔ host link: mutual certificates from one booth CA. Both sides
// verify the peer's chain and refuse a peer without a certificate; TLS 1.2 is the oldest
// version spoken. A booth's certificate names it in its CN; a host's in its CN too.
#pragma once

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace bodybooth::link {

namespace asio = boost::asio;
using TlsStream = asio::ssl::stream<asio::ip::tcp::socket>;

struct TlsFiles {
  std::filesystem::path ca;    // the CA that signed every booth and host certificate (PEM)
  std::filesystem::path cert;  // this side's certificate (PEM)
  std::filesystem::path key;   // its private key (PEM)
  // The CA's revocation list (PEM, `bodybooth-certs revoke`): a peer whose certificate it
  // lists is refused. Optional; once set, it must be there and current.
  std::filesystem::path crl;
  bool operator==(const TlsFiles&) const = default;
};

class TlsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws TlsError naming the file that cannot be read or does not fit.
asio::ssl::context makeContext(const TlsFiles& files, bool server);

// The CN of the peer's verified certificate ("" when there is none).
std::string peerCommonName(TlsStream& stream);

// Whether the CRL file lists the peer's certificate (a link that was up before the CRL was
// loaded). Throws TlsError when the file cannot be read as a CRL.
bool peerRevoked(TlsStream& stream, const std::filesystem::path& crl);

}  // namespace bodybooth::link
