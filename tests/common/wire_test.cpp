// The link's frames and scan packages: round trips, a stream read as a connection reads it, and
// each kind of bad input named in its error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::wire {
namespace {
namespace fs = std::filesystem;

v1::Frame heartbeat(uint64_t ms) {
  v1::Frame f;
  f.mutable_heartbeat()->set_sent_unix_ms(ms);
  return f;
}

std::span<const uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// The frames of a byte stream, read as link::readFrame reads a connection: a header, then
// the body it announces. A partial frame at the end is left unread.
std::vector<v1::Frame> decodeStream(const std::string& stream, const Limits& limits = {}) {
  std::vector<v1::Frame> out;
  const auto* p = reinterpret_cast<const uint8_t*>(stream.data());
  size_t at = 0;
  while (stream.size() - at >= kHeaderBytes) {
    const uint32_t length =
        decodeHeader(std::span<const uint8_t, kHeaderBytes>(p + at, kHeaderBytes), limits);
    if (stream.size() - at - kHeaderBytes < length)
      break;
    out.push_back(decodeBody({p + at + kHeaderBytes, length}));
    at += kHeaderBytes + length;
  }
  return out;
}

// Expects a WireError whose message contains `part`.
template <typename F>
void expectWireError(F&& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one with \"" << part << "\"";
  } catch (const WireError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(FrameTest, RoundTripsAndAPartialFrameWaits) {
  v1::Frame a = heartbeat(42);
  v1::Frame b;
  b.mutable_hello()->set_booth_id("booth-1");
  b.mutable_hello()->set_software("bodyboothd test");
  const std::string stream = encodeFrame(a) + encodeFrame(b) + encodeFrame(a);
  const std::vector<v1::Frame> got = decodeStream(stream);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].heartbeat().sent_unix_ms(), 42u);
  EXPECT_EQ(got[1].hello().booth_id(), "booth-1");
  EXPECT_EQ(got[2].heartbeat().sent_unix_ms(), 42u);
  EXPECT_EQ(decodeStream(stream.substr(0, stream.size() - 1)).size(), 2u);
}

TEST(FrameTest, HeaderIsMagicVersionFlagsLength) {
  const std::string f = encodeFrame(heartbeat(1));
  ASSERT_GE(f.size(), kHeaderBytes);
  EXPECT_EQ(f.substr(0, 4), "BBTH");
  EXPECT_EQ(static_cast<uint8_t>(f[4]), 0);
  EXPECT_EQ(static_cast<uint8_t>(f[5]), kProtocolVersion);
  const uint32_t length = (uint32_t(uint8_t(f[8])) << 24) | (uint32_t(uint8_t(f[9])) << 16) |
                          (uint32_t(uint8_t(f[10])) << 8) | uint8_t(f[11]);
  EXPECT_EQ(length, f.size() - kHeaderBytes);
}

TEST(FrameTest, BadHeadersAreNamed) {
  const std::string good = encodeFrame(heartbeat(7));
  auto decodeWith = [&](size_t at, char value) {
    std::string f = good;
    f[at] = value;
    (void)decodeStream(f);
  };
  expectWireError([&] { decodeWith(0, 'X'); }, "bad magic");
  expectWireError([&] { decodeWith(5, 2); }, "protocol version 2");
  expectWireError([&] { decodeWith(7, 1); }, "flags");
  expectWireError([&] { decodeWith(8, 0x7F); }, "exceeds");
  std::string empty = good.substr(0, kHeaderBytes);
  for (int i = 8; i < 12; ++i)
    empty[i] = 0;
  expectWireError([&] { (void)decodeStream(empty); }, "empty body");
}

TEST(FrameTest, LimitIsTheConfiguredOne) {
  Limits small;
  small.max_frame_bytes = 64;
  v1::Frame big;
  big.mutable_error()->set_reason(std::string(100, 'x'));
  expectWireError([&] { encodeFrame(big, small); }, "outside");
  expectWireError([&] { (void)decodeStream(encodeFrame(big), small); }, "64-byte limit");
}

TEST(FrameTest, GarbageBodiesAndUnknownMessagesAreRefused) {
  // A body of a field number this version does not know parses, but carries nothing.
  const std::string unknown = "\xF8\x07\x01";  // field 127, varint 1
  const Header h = encodeHeader(static_cast<uint32_t>(unknown.size()));
  std::string frame(h.begin(), h.end());
  frame += unknown;
  expectWireError([&] { (void)decodeStream(frame); }, "no message this version knows");
  const std::string garbage = "\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF\xFF";
  expectWireError([&] { decodeBody(bytes(garbage)); }, "not a valid message");
}

TEST(FrameTest, RandomCorruptionNeverCrashesTheDecoder) {
  std::mt19937 rng(5);
  v1::Frame f;
  f.mutable_package()->set_scan_id(scan::newScanId());
  f.mutable_package()->add_files()->set_name("manifest.json");
  f.mutable_package()->mutable_files(0)->set_data(std::string(300, 'a'));
  const std::string good = encodeFrame(f);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i)
      s[rng() % s.size()] = static_cast<char>(rng());
    s.resize(rng() % 3 == 0 ? rng() % s.size() : s.size());
    try {
      (void)decodeStream(s);
    } catch (const WireError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
}

class PackageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bodybooth-package-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scan/raw");
    scan::Manifest m;
    m.scan_id = scan::newScanId();
    scan::writeManifest(dir_ / "scan", m);
    scan::writeFileAtomic(dir_ / "scan/front_mask.png", std::string(1000, '\x01'));
    scan::writeFileAtomic(dir_ / "scan/raw/tpose_front.jpg", std::string(2000, '\x02'));
    id_ = m.scan_id;
  }
  void TearDown() override { fs::remove_all(dir_); }

  v1::ScanPackage withFile(const std::string& name, const std::string& data = "x") {
    v1::ScanPackage p = packScanDir(dir_ / "scan");
    auto* f = p.add_files();
    f->set_name(name);
    f->set_data(data);
    return p;
  }

  fs::path dir_;
  std::string id_;
};

TEST_F(PackageTest, PacksAndWritesBackTheSameFiles) {
  const v1::ScanPackage p = packScanDir(dir_ / "scan");
  EXPECT_EQ(p.scan_id(), id_);
  ASSERT_EQ(p.files_size(), 3);
  EXPECT_EQ(p.files(0).name(), "front_mask.png");
  EXPECT_EQ(p.files(1).name(), "manifest.json");
  EXPECT_EQ(p.files(2).name(), "raw/tpose_front.jpg");
  writePackage(p, dir_ / "copy");
  EXPECT_EQ(packScanDir(dir_ / "copy").SerializeAsString(), p.SerializeAsString());
  expectWireError([&] { writePackage(p, dir_ / "copy"); }, "already exists");
}

TEST_F(PackageTest, NamesThatCouldEscapeOrHideAreRefused) {
  for (const char* bad : {"../x", "/etc/passwd", "raw/../../x", ".hidden", "raw/.x", "a/b/c", "",
                          "raw/", "with space", "back\\slash", "raw//x"}) {
    expectWireError([&] { checkPackage(withFile(bad)); }, "is not allowed");
  }
  // Dots inside a name are only dots (the fuzzer's first report: its check was too strict).
  EXPECT_NO_THROW(checkPackage(withFile("raw/front..jpg")));
  EXPECT_NO_THROW(checkPackage(withFile("a.b-c_d")));
  expectWireError([&] { checkPackage(withFile("front_mask.png")); }, "appears twice");
  expectWireError([&] { checkPackage(withFile("front_mask.png/x")); }, "also a directory");
}

TEST_F(PackageTest, LimitsAndManifestAreChecked) {
  Limits limits;
  limits.max_file_bytes = 1500;
  expectWireError([&] { packScanDir(dir_ / "scan", limits); }, "file limit");
  limits = {};
  limits.max_package_bytes = 2500;
  expectWireError([&] { checkPackage(packScanDir(dir_ / "scan"), limits); }, "package limit");
  limits = {};
  limits.max_files = 2;
  expectWireError([&] { packScanDir(dir_ / "scan", limits); }, "package limit");

  v1::ScanPackage p = packScanDir(dir_ / "scan");
  p.set_scan_id(scan::newScanId());
  expectWireError([&] { checkPackage(p); }, "manifest.json names scan " + id_);
  p.set_scan_id("not-a-uuid");
  expectWireError([&] { checkPackage(p); }, "is not a UUID");
  p = packScanDir(dir_ / "scan");
  p.mutable_files(1)->set_data("{ not json");
  expectWireError([&] { checkPackage(p); }, "manifest.json");
  p.mutable_files()->DeleteSubrange(1, 1);
  expectWireError([&] { checkPackage(p); }, "no manifest.json");
}

}  // namespace
}  // namespace bodybooth::wire
