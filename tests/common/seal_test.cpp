// Sealed scan packages: only the host they are sealed to opens them; another host's key,
// an altered byte, or bytes that are no sealed package are refused, naming why; nothing of
// the person's files shows through the sealed bytes.
#include "common/seal/seal.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace bodybooth::seal {
namespace {
namespace fs = std::filesystem;

class SealTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("bodybooth-seal-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
    for (const std::string& cmd : {certs + "ca " + (root_ / "pki").string(),
                                   certs + "host " + (root_ / "pki").string() + " host-1",
                                   certs + "host " + (root_ / "pki").string() + " host-2"}) {
      ASSERT_EQ(std::system((cmd + " > /dev/null").c_str()), 0) << cmd;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path pki(const std::string& file) { return root_ / "pki" / file; }

  static wire::v1::ScanPackage package() {
    wire::v1::ScanPackage p;
    p.set_scan_id("6f1c2f8e-8a53-4a8e-9d52-3b1f0f6a9c11");
    auto* f = p.add_files();
    f->set_name("front_colour.jpg");
    f->set_data("a photograph of the person in the booth");
    return p;
  }
  static inline fs::path root_;
};

TEST_F(SealTest, OnlyTheHostItIsSealedToOpensIt) {
  const std::string sealed = sealPackage(package(), pki("host-1.crt"));
  EXPECT_EQ(sealed.find("photograph"), std::string::npos);
  EXPECT_EQ(sealed.find("front_colour"), std::string::npos);
  const wire::v1::ScanPackage opened = unsealPackage(sealed, pki("host-1.crt"), pki("host-1.key"));
  EXPECT_EQ(opened.SerializeAsString(), package().SerializeAsString());
  // Sealed twice, it differs (a fresh key each time).
  EXPECT_NE(sealPackage(package(), pki("host-1.crt")), sealed);
}

TEST_F(SealTest, AnotherKeyAnAlteredByteOrNoSealAreRefused) {
  const std::string sealed = sealPackage(package(), pki("host-1.crt"));
  auto refusal = [](const std::string& bytes, const std::string& host) {
    try {
      unsealPackage(bytes, pki(host + ".crt"), pki(host + ".key"));
      return std::string("opened");
    } catch (const SealError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_NE(refusal(sealed, "host-2").find("sealed to another host, or altered"),
            std::string::npos);
  std::string altered = sealed;
  altered[altered.size() - 40] ^= 0x01;  // in the encrypted content
  EXPECT_NE(refusal(altered, "host-1").find("cannot be opened"), std::string::npos);
  EXPECT_NE(refusal("not a package", "host-1").find("not a sealed scan package"),
            std::string::npos);
  EXPECT_THROW(checkRecipient(pki("missing.crt")), SealError);
  EXPECT_THROW(checkRecipient(pki("host-1.key")), SealError);
  EXPECT_NO_THROW(checkRecipient(pki("host-1.crt")));
}

}  // namespace
}  // namespace bodybooth::seal
