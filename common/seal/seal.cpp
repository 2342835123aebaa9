#include "common/seal/seal.hpp"

#include <openssl/cms.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cstdio>
#include <memory>

namespace bodybooth::seal {
namespace {

template <auto Free>
struct Deleter {
  template <typename T>
  void operator()(T* p) const {
    Free(p);
  }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Cms = std::unique_ptr<CMS_ContentInfo, Deleter<CMS_ContentInfo_free>>;
struct CertStackFree {
  void operator()(STACK_OF(X509) * s) const { sk_X509_free(s); }
};

// OpenSSL's reason for the last failure, as ": <reason>" ("" when it gave none).
std::string reason() {
  const unsigned long e = ERR_get_error();
  char text[256] = "";
  if (e != 0)
    ERR_error_string_n(e, text, sizeof text);
  ERR_clear_error();
  return e != 0 ? std::string(": ") + text : "";
}

Bio openFile(const std::filesystem::path& path, const char* what) {
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio)
    throw SealError(path.string() + ": cannot read the " + what);
  return bio;
}

Cert readCert(const std::filesystem::path& path) {
  Cert cert(PEM_read_bio_X509(openFile(path, "certificate").get(), nullptr, nullptr, nullptr));
  if (!cert)
    throw SealError(path.string() + ": not a certificate" + reason());
  return cert;
}

std::string drain(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<size_t>(n));
}

}  // namespace

void checkRecipient(const std::filesystem::path& recipient_cert) {
  readCert(recipient_cert);
}

std::string sealPackage(const wire::v1::ScanPackage& package,
                        const std::filesystem::path& recipient_cert) {
  const Cert cert = readCert(recipient_cert);
  const std::string plain = package.SerializeAsString();
  Bio in(BIO_new_mem_buf(plain.data(), static_cast<int>(plain.size())));
  std::unique_ptr<STACK_OF(X509), CertStackFree> recipients(sk_X509_new_null());
  if (!in || !recipients || !sk_X509_push(recipients.get(), cert.get()))
    throw SealError("sealing scan " + package.scan_id() + ": out of memory");
  const Cms cms(CMS_encrypt(recipients.get(), in.get(), EVP_aes_256_gcm(), CMS_BINARY));
  if (!cms)
    throw SealError("sealing scan " + package.scan_id() + " to " + recipient_cert.string() + ": " +
                    reason());
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || i2d_CMS_bio(out.get(), cms.get()) != 1)
    throw SealError("sealing scan " + package.scan_id() + reason());
  return drain(out.get());
}

wire::v1::ScanPackage unsealPackage(std::string_view sealed, const std::filesystem::path& cert_file,
                                    const std::filesystem::path& key_file) {
  const Cert cert = readCert(cert_file);
  const Key key(
      PEM_read_bio_PrivateKey(openFile(key_file, "private key").get(), nullptr, nullptr, nullptr));
  if (!key)
    throw SealError(key_file.string() + ": not a private key" + reason());
  Bio in(BIO_new_mem_buf(sealed.data(), static_cast<int>(sealed.size())));
  const Cms cms(d2i_CMS_bio(in.get(), nullptr));
  if (!cms)
    throw SealError("not a sealed scan package (CMS)" + reason());
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || CMS_decrypt(cms.get(), key.get(), cert.get(), nullptr, out.get(), CMS_BINARY) != 1)
    throw SealError("the sealed package cannot be opened with " + key_file.string() +
                    " (sealed to another host, or altered)" + reason());
  wire::v1::ScanPackage package;
  const std::string plain = drain(out.get());
  if (!package.ParseFromString(plain))
    throw SealError("the sealed package holds no scan package");
  return package;
}

}  // namespace bodybooth::seal
