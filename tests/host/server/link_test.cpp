// The appliance ↔ host link over real TLS on loopback: a booth's uplink delivers spooled
// scans to a server, which stores each once and reconstructs it; redelivery is idempotent;
// peers without the right certificate, with a mismatched booth id or sending bad frames are
// refused while the server keeps serving the good booth.
#include <atomic>
#include <fstream>

#include "common/seal/seal.hpp"
#include "common/wire/package.hpp"
#include "host/server/control.hpp"
#include "tests/host/server/link_fixture.hpp"

namespace bodybooth {
namespace {
namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace v1 = wire::v1;
using namespace std::chrono_literals;

class LinkTest : public testing_support::LinkFixture {};
using testing_support::waitFor;

TEST_F(LinkTest, DeliversSpooledScansWhichTheHostStoresAndReconstructs) {
  const std::string a = spoolScan(dir_ / "spool");
  const std::string b = spoolScan(dir_ / "spool");
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 2; })) << up.stats().last_error;
  EXPECT_TRUE(uplink::spooledPackages(dir_ / "spool").empty());
  ASSERT_TRUE(waitFor(
      [&] {
        const auto list = store_->list();
        return list.size() == 2 && list[0].status == "done" && list[1].status == "done";
      },
      60s));
  for (const std::string& id : {a, b}) {
    const auto r = store_->find(id);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->booth_id, "booth-1");
    EXPECT_TRUE(fs::exists(store_->dirOf(id) / "model.wrl"));
    EXPECT_TRUE(fs::exists(store_->dirOf(id) / "measurements.json"));
    EXPECT_TRUE(fs::exists(store_->dirOf(id) / "front_mask.png"));
  }
  EXPECT_TRUE(up.stats().connected);
  // The control socket is for the service's user and group only.
  EXPECT_EQ(fs::status(dir_ / "host.sock").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                fs::perms::group_write);
}

TEST_F(LinkTest, RedeliveryOfAStoredScanIsAcknowledgedAndNotStoredTwice) {
  const std::string id = spoolScan(dir_ / "spool");
  const fs::path copy = dir_ / "copy";
  fs::copy(dir_ / "spool" / id, copy, fs::copy_options::recursive);
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 1; })) << up.stats().last_error;
  // As if the acknowledgement had been lost: the booth still has the scan and sends it again.
  fs::rename(copy, dir_ / "spool" / id);
  up.wake();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 2; })) << up.stats().last_error;
  EXPECT_EQ(store_->list().size(), 1u);
  EXPECT_TRUE(uplink::spooledPackages(dir_ / "spool").empty());
}

TEST_F(LinkTest, AnInvalidPackageIsSetAsideNotResentForever) {
  const std::string id = spoolScan(dir_ / "spool");
  std::ofstream(dir_ / "spool" / id / ".hidden") << "x";  // a name no package may carry
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().rejected == 1; })) << up.stats().last_error;
  EXPECT_TRUE(fs::exists(dir_ / "spool/rejected" / id / "manifest.json"));
  std::ifstream reason(dir_ / "spool/rejected" / (id + ".reason"));
  std::string text((std::istreambuf_iterator<char>(reason)), {});
  EXPECT_NE(text.find("is not allowed"), std::string::npos) << text;
  EXPECT_TRUE(store_->list().empty());
}

TEST_F(LinkTest, WrongPeersAndBadFramesAreRefusedWhileAGoodBoothIsServed) {
  spoolScan(dir_ / "spool");
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();

  EXPECT_NE(rawClient("pki", "", frame(hello("booth-1"))).find("read:"), std::string::npos);
  EXPECT_NE(rawClient("other", "booth-1", frame(hello("booth-1"))).find("read:"),
            std::string::npos);
  EXPECT_EQ(rawClient("pki", "booth-2", frame(hello("booth-1"))),
            "error: booth id \"booth-1\" does not match its certificate (CN \"booth-2\")");
  v1::Frame hb;
  hb.mutable_heartbeat()->set_sent_unix_ms(1);
  EXPECT_EQ(rawClient("pki", "booth-2", frame(hb)),
            "error: the first frame must be hello, not heartbeat");
  std::string bad = frame(hello("booth-2")) + frame(hb);
  bad[bad.size() - frame(hb).size()] = 'X';
  EXPECT_EQ(rawClient("pki", "booth-2", bad).substr(0, 7), "welcome");
  std::string version = frame(hb);
  version[5] = 9;
  const std::string reply = rawClient("pki", "booth-2", frame(hello("booth-2")) + version);
  EXPECT_EQ(reply, "welcome");  // the Error frame follows the Welcome
  std::string huge = frame(hb).substr(0, wire::kHeaderBytes);
  huge[8] = '\x7F';
  huge[9] = huge[10] = huge[11] = 0;
  EXPECT_EQ(rawClient("pki", "booth-2", huge),
            "error: frame header: body of 2130706432 bytes "
            "exceeds the 65536-byte limit");

  // A package the host cannot store is rejected, naming why; the link stays up.
  v1::Frame pkg;
  pkg.mutable_package()->set_scan_id(scan::newScanId());
  pkg.mutable_package()->add_files()->set_name("../../etc/passwd");
  EXPECT_EQ(rawClient("pki", "booth-2", frame(hello("booth-2")) + frame(pkg)), "welcome");

  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 1; })) << up.stats().last_error;
  EXPECT_EQ(up.stats().connections, 1) << "the good booth's link was never dropped";
  EXPECT_EQ(store_->list().size(), 1u);
}

// The host's resident memory, in bytes.
size_t residentBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<size_t>(::sysconf(_SC_PAGESIZE));
}

// Strangers with valid certificates announcing huge frames: before they say who they are
// only small frames are read, and an identified booth's frame costs what it has sent, not
// what it announced. Eight such connections cost the host (this process) under 64 MB.
TEST_F(LinkTest, StrangersAnnouncingHugeFramesCostTheHostLittle) {
  asio::io_context io;
  asio::ssl::context ctx(asio::ssl::context::tls_client);
  ctx.load_verify_file((root_ / "pki/ca.crt").string());
  ctx.use_certificate_chain_file((root_ / "pki/booth-2.crt").string());
  ctx.use_private_key_file((root_ / "pki/booth-2.key").string(), asio::ssl::context::pem);
  ctx.set_verify_mode(asio::ssl::verify_peer);
  v1::Frame hb;
  hb.mutable_heartbeat()->set_sent_unix_ms(1);
  std::string announce = frame(hb).substr(0, wire::kHeaderBytes);
  const uint32_t claimed = 90u << 20;
  for (int i = 0; i < 4; ++i)
    announce[8 + i] = static_cast<char>((claimed >> (8 * (3 - i))) & 0xFF);
  const std::string some(4u << 20, 'x');

  const size_t before = residentBytes();
  std::vector<std::unique_ptr<link::TlsStream>> links;
  auto open = [&](const std::string& bytes) {
    auto s = std::make_unique<link::TlsStream>(io, ctx);
    boost::system::error_code ec;
    s->lowest_layer().connect({asio::ip::make_address("127.0.0.1"), server_->port()}, ec);
    ASSERT_FALSE(ec) << ec.message();
    s->handshake(asio::ssl::stream_base::client, ec);
    ASSERT_FALSE(ec) << ec.message();
    asio::write(*s, asio::buffer(bytes), ec);  // a refused stranger's link may be gone already
    links.push_back(std::move(s));
  };
  for (int i = 0; i < 7; ++i)
    open(announce + some);                          // before any hello
  open(frame(hello("booth-2")) + announce + some);  // identified, then a frame never finished
  std::this_thread::sleep_for(500ms);
  const size_t after = residentBytes();
  EXPECT_LT(after - std::min(after, before), 64u << 20)
      << "from " << before / 1e6 << " MB to " << after / 1e6 << " MB";
  EXPECT_EQ(rawClient("pki", "booth-1", frame(hello("booth-1"))), "welcome") << "still serving";
}

// More links than allowed from one address are refused before any TLS; the others go on.
TEST_F(LinkTest, LinksFromOneAddressAreBounded) {
  stopServer();
  server::ServerConfig c = serverConfig();
  c.max_connections_per_address = 2;
  startServer(c);
  spoolScan(dir_ / "spool");
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 1; })) << up.stats().last_error;
  EXPECT_EQ(rawClient("pki", "booth-2", frame(hello("booth-2"))), "welcome");
  // The booth's link and one stranger's held open: the next one is refused at once.
  asio::io_context io;
  asio::ip::tcp::socket held(io);
  held.connect({asio::ip::make_address("127.0.0.1"), server_->port()});
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(rawClient("pki", "booth-2", frame(hello("booth-2"))).substr(0, 10), "handshake:");
  EXPECT_TRUE(up.stats().connected);
}

// A stolen booth retired: its certificate revoked and the list reloaded, its link is closed
// and it is refused from then on; the other booths are served throughout.
TEST_F(LinkTest, ARevokedBoothIsClosedAndRefusedAfterAReload) {
  const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
  const std::string pki = (root_ / "pki").string();
  ASSERT_EQ(std::system((certs + "booth " + pki + " booth-9 > /dev/null").c_str()), 0);
  ASSERT_EQ(std::system((certs + "crl " + pki + " > /dev/null").c_str()), 0);
  stopServer();
  server::ServerConfig c = serverConfig();
  c.tls.crl = root_ / "pki/crl.pem";
  startServer(c);
  uplink::Uplink good(boothConfig("booth-1", dir_ / "spool"), nullptr);
  fs::create_directories(dir_ / "spool-9");
  uplink::Uplink stolen(boothConfig("booth-9", dir_ / "spool-9"), nullptr);
  good.start();
  stolen.start();
  ASSERT_TRUE(waitFor([&] { return good.stats().connected && stolen.stats().connected; }));

  ASSERT_EQ(std::system((certs + "revoke " + pki + " booth-9 > /dev/null").c_str()), 0);
  server_->reload();
  ASSERT_TRUE(waitFor([&] { return !stolen.stats().connected; }));
  EXPECT_NE(stolen.stats().last_error.find("the booth's certificate is revoked"), std::string::npos)
      << stolen.stats().last_error;
  std::this_thread::sleep_for(1s);  // it tries again and again
  EXPECT_FALSE(stolen.stats().connected);
  EXPECT_EQ(stolen.stats().connections, 1);
  EXPECT_TRUE(good.stats().connected);
  EXPECT_EQ(good.stats().connections, 1);
  spoolScan(dir_ / "spool-9");
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(store_->list().empty()) << "nothing from the revoked booth is stored";
}

// A person's scan erased through the control socket: gone from the store, and when the
// booth sends it again (a copy it still had) the host acknowledges it without storing it, so
// the booth deletes its copy too.
TEST_F(LinkTest, AnErasedScanIsNotStoredAgainAndTheBoothDeletesItsCopy) {
  const std::string id = spoolScan(dir_ / "spool");
  const fs::path copy = dir_ / "copy";
  fs::copy(dir_ / "spool" / id, copy, fs::copy_options::recursive);
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor(
      [&] {
        const auto r = store_->find(id);
        return r && (r->status == "done" || r->status == "failed");
      },
      60s));
  v1::ControlRequest req;
  req.mutable_erase_scan()->set_scan_id(id);
  const v1::ControlReply erased = server::control(dir_ / "host.sock", req, 10s);
  ASSERT_TRUE(erased.ok()) << erased.message();
  EXPECT_NE(erased.message().find("erased scan " + id), std::string::npos) << erased.message();
  EXPECT_FALSE(fs::exists(store_->dirOf(id)));
  const v1::ControlReply again = server::control(dir_ / "host.sock", req, 10s);
  EXPECT_FALSE(again.ok());
  EXPECT_NE(again.message().find("already erased"), std::string::npos) << again.message();

  fs::rename(copy, dir_ / "spool" / id);
  up.wake();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 2; })) << up.stats().last_error;
  EXPECT_TRUE(uplink::spooledPackages(dir_ / "spool").empty());
  EXPECT_FALSE(fs::exists(store_->dirOf(id)));
  EXPECT_TRUE(store_->list().empty());
}

// A booth that seals its spool: the host opens each package with its key, stores and
// reconstructs it; one sealed to another host is rejected, naming why.
TEST_F(LinkTest, SealedPackagesAreOpenedByTheHostAndOnlyByIt) {
  fs::create_directories(dir_ / "plain");
  auto sealScan = [&](const fs::path& to) {
    const std::string id = spoolScan(dir_ / "plain");
    const fs::path file = dir_ / "spool" / (id + ".sealed");
    scan::writeFileAtomic(file, seal::sealPackage(wire::packScanDir(dir_ / "plain" / id), to));
    return id;
  };
  const std::string good = sealScan(root_ / "pki/host-1.crt");
  ASSERT_EQ(
      std::system((std::string(BODYBOOTH_CERTS_SCRIPT) + " ca " + (root_ / "elsewhere").string() +
                   " > /dev/null && " + BODYBOOTH_CERTS_SCRIPT + " host " +
                   (root_ / "elsewhere").string() + " host-9 > /dev/null")
                      .c_str()),
      0);
  const std::string stray = sealScan(root_ / "elsewhere/host-9.crt");
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 1 && up.stats().rejected == 1; }))
      << up.stats().last_error;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto r = store_->find(good);
        return r && r->status == "done";
      },
      60s));
  EXPECT_TRUE(fs::exists(store_->dirOf(good) / "model.wrl"));
  EXPECT_FALSE(store_->find(stray));
  std::ifstream reason(dir_ / "spool/rejected" / (stray + ".sealed.reason"));
  const std::string text((std::istreambuf_iterator<char>(reason)), {});
  EXPECT_NE(text.find("sealed to another host"), std::string::npos) << text;
}

// A booth's tracking run through the host's control socket: the frames the booth streams are
// in the store as they arrive; the reply names them; a booth that goes mid-run ends the wait
// at once, its frames kept.
v1::Frame trackedFrame(uint64_t request_id, uint32_t index) {
  v1::Frame f;
  v1::TrackedFrame* t = f.mutable_tracked_frame();
  t->set_request_id(request_id);
  t->set_index(index);
  for (const char* arm : {"left", "right"}) {
    for (const char* joint : {"shoulder", "elbow", "wrist"}) {
      v1::JointAngle* j = t->add_joints();
      j->set_arm(arm);
      j->set_joint(joint);
      j->set_tracked(true);
      j->set_angle_deg(index);
    }
  }
  return f;
}

TEST_F(LinkTest, ATrackingRunStreamsIntoTheStoreAndEndsWhenTheBoothGoes) {
  std::atomic<int> runs{0};
  std::atomic<bool> half_done{false};
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"),
                    [&](const v1::Request& r, uplink::Responder respond) {
                      ASSERT_TRUE(r.has_start_tracking());
                      const int run = ++runs;
                      for (uint32_t i = 0; i < 3; ++i)
                        respond.send(trackedFrame(r.request_id(), i));
                      if (run == 1) {
                        v1::Reply reply;
                        reply.set_request_id(r.request_id());
                        reply.set_ok(true);
                        reply.set_message("tracked 3 frames");
                        respond.reply(std::move(reply));
                      } else {
                        half_done = true;  // and never a reply: the booth goes
                      }
                    });
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().connected; })) << up.stats().last_error;
  v1::ControlRequest req;
  req.mutable_booth()->set_booth_id("booth-1");
  req.mutable_booth()->mutable_request()->mutable_start_tracking()->set_max_frames(3);
  const v1::ControlReply done = server::control(dir_ / "host.sock", req, 20s);
  ASSERT_TRUE(done.ok()) << done.message();
  EXPECT_NE(done.message().find("tracked 3 frames; 3 frames of angles in "), std::string::npos)
      << done.message();
  const fs::path tracks = dir_ / "store/tracks/booth-1";
  ASSERT_EQ(std::distance(fs::directory_iterator(tracks), fs::directory_iterator()), 1);
  const fs::path run = fs::directory_iterator(tracks)->path();
  std::ifstream csv(run / "angles.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line))
    ++lines;
  EXPECT_EQ(lines, 1 + 3 * 6);

  std::thread leave([&] {
    if (waitFor([&] { return half_done.load(); }))
      up.stop();
  });
  // Within the control call's 20 s, not the 30 s a silent booth is given: the link's end
  // ends the wait.
  const v1::ControlReply gone = server::control(dir_ / "host.sock", req, 20s);
  leave.join();
  EXPECT_FALSE(gone.ok());
  EXPECT_NE(
      gone.message().find("booth booth-1 did not answer: it disconnected; 3 frames of angles"),
      std::string::npos)
      << gone.message();
  EXPECT_EQ(std::distance(fs::directory_iterator(tracks), fs::directory_iterator()), 2);
}

TEST_F(LinkTest, TheUplinkReconnectsWhenTheHostComesBack) {
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().connected; }));
  const uint16_t port = server_->port();
  stopServer();  // the host goes away…
  ASSERT_TRUE(waitFor([&] { return !up.stats().connected; }));
  spoolScan(dir_ / "spool");
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(up.stats().uploaded, 0);
  // …and comes back on the same port, with the same store.
  server::ServerConfig c = serverConfig();
  c.port = port;
  startServer(c);
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 1; })) << up.stats().last_error;
  EXPECT_GE(up.stats().connections, 2);
}

}  // namespace
}  // namespace bodybooth
