#include "common/link/tls.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <cstdio>
#include <fstream>
#include <memory>

namespace bodybooth::link {
namespace {

std::string openSslReason() {
  const unsigned long e = ERR_get_error();
  char text[256] = "unknown reason";
  if (e != 0)
    ERR_error_string_n(e, text, sizeof(text));
  ERR_clear_error();
  return text;
}

struct CrlFree {
  void operator()(X509_CRL* c) const { X509_CRL_free(c); }
};
using Crl = std::unique_ptr<X509_CRL, CrlFree>;

Crl readCrl(const std::filesystem::path& path) {
  FILE* f = std::fopen(path.c_str(), "r");
  if (!f)
    throw TlsError("TLS: " + path.string() + ": cannot read the revocation list");
  Crl crl(PEM_read_X509_CRL(f, nullptr, nullptr, nullptr));
  std::fclose(f);
  if (!crl)
    throw TlsError("TLS: " + path.string() + ": not a revocation list: " + openSslReason());
  return crl;
}

void requireFile(const std::filesystem::path& path, const char* what) {
  if (path.empty())
    throw TlsError(std::string("TLS: no ") + what + " file configured");
  if (!std::ifstream(path))
    throw TlsError("TLS: " + path.string() + ": cannot read the " + what);
}

}  // namespace

asio::ssl::context makeContext(const TlsFiles& files, bool server) {
  requireFile(files.ca, "CA certificate");
  requireFile(files.cert, "certificate");
  requireFile(files.key, "private key");
  asio::ssl::context ctx(server ? asio::ssl::context::tls_server : asio::ssl::context::tls_client);
  ctx.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                  asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                  asio::ssl::context::no_tlsv1_1 | asio::ssl::context::single_dh_use);
  SSL_CTX* native = ctx.native_handle();
  if (SSL_CTX_load_verify_locations(native, files.ca.c_str(), nullptr) != 1)
    throw TlsError("TLS: " + files.ca.string() + ": not a CA certificate: " + openSslReason());
  if (SSL_CTX_use_certificate_chain_file(native, files.cert.c_str()) != 1)
    throw TlsError("TLS: " + files.cert.string() + ": not a certificate: " + openSslReason());
  if (SSL_CTX_use_PrivateKey_file(native, files.key.c_str(), SSL_FILETYPE_PEM) != 1)
    throw TlsError("TLS: " + files.key.string() + ": not a private key: " + openSslReason());
  if (SSL_CTX_check_private_key(native) != 1)
    throw TlsError("TLS: " + files.key.string() + " does not belong to " + files.cert.string());
  if (!files.crl.empty()) {
    // Checked with every peer's chain: its signature, its dates, and the peer's serial.
    X509_STORE* store = SSL_CTX_get_cert_store(native);
    if (X509_STORE_add_crl(store, readCrl(files.crl).get()) != 1)
      throw TlsError("TLS: " + files.crl.string() + ": " + openSslReason());
    X509_STORE_set_flags(store, X509_V_FLAG_CRL_CHECK);
  }
  ctx.set_verify_mode(asio::ssl::verify_peer | asio::ssl::verify_fail_if_no_peer_cert);
  return ctx;
}

bool peerRevoked(TlsStream& stream, const std::filesystem::path& crl_file) {
  const Crl crl = readCrl(crl_file);
  X509* cert = SSL_get0_peer_certificate(stream.native_handle());
  X509_REVOKED* entry = nullptr;
  return cert && X509_CRL_get0_by_cert(crl.get(), &entry, cert) == 1;
}

std::string peerCommonName(TlsStream& stream) {
  X509* cert = SSL_get1_peer_certificate(stream.native_handle());
  if (!cert)
    return "";
  char cn[256] = "";
  X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, cn, sizeof(cn));
  X509_free(cert);
  return cn;
}

}  // namespace bodybooth::link
