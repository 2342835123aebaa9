// A booth's spooled scans sealed to the host: CMS (RFC 5652) authenticated enveloped data,
// AES-256-GCM under a key agreed (ECDH) with the host certificate's public key, by OpenSSL.
// The booth holds only that certificate, so a stolen booth's spool reveals no one; only the
// host, with its private key, opens a sealed package.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "common/wire/frame.hpp"

namespace bodybooth::seal {

class SealError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws SealError unless `recipient_cert` is a certificate packages can be sealed to.
void checkRecipient(const std::filesystem::path& recipient_cert);

// The package's serialised bytes sealed to the certificate in `recipient_cert` (PEM).
std::string sealPackage(const wire::v1::ScanPackage& package,
                        const std::filesystem::path& recipient_cert);

// Opens what sealPackage made with the recipient's certificate and private key (PEM). Throws
// SealError naming the fault: not a sealed package, sealed to another key, tampered with.
wire::v1::ScanPackage unsealPackage(std::string_view sealed, const std::filesystem::path& cert,
                                    const std::filesystem::path& key);

}  // namespace bodybooth::seal
