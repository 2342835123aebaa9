// The link tests' fixture: certificates for a host and two booths (and a stranger's CA), the
// sample's scan and cameras, a server on loopback over a scan store, and booths' uplinks.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <thread>

#include "appliance/pipeline/process_capture.hpp"
#include "appliance/uplink/uplink.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/calib/calibrate.hpp"
#include "host/server/server.hpp"

namespace bodybooth::testing_support {
namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace v1 = wire::v1;
using namespace std::chrono_literals;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

// Polls `done` every 20 ms for at most `limit`.
template <typename F>
bool waitFor(F&& done, std::chrono::milliseconds limit = 30s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done())
      return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

class LinkFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("bodybooth-link-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
    const std::string quiet = " > /dev/null";
    for (const std::string& cmd : {certs + "ca " + (root_ / "pki").string(),
                                   certs + "host " + (root_ / "pki").string() + " host-1",
                                   certs + "booth " + (root_ / "pki").string() + " booth-1",
                                   certs + "booth " + (root_ / "pki").string() + " booth-2",
                                   certs + "ca " + (root_ / "other").string(),
                                   certs + "booth " + (root_ / "other").string() + " booth-1"}) {
      ASSERT_EQ(std::system((cmd + quiet).c_str()), 0) << cmd;
    }
    std::vector<scan::StepError> errors;
    const auto images = pipeline::loadCapture(kSample, errors);
    ASSERT_TRUE(pipeline::processCapture(images, root_ / "sample-scan", {}, errors).ok());
    const calib::Cube cube = calib::loadCube(kSample / "calib/cube_marks.json");
    scan::writeFileAtomic(
        root_ / "cameras.json",
        calib::camerasJson(
            {calib::calibrateFromImage(cube, "front", kSample / "images/cube_front.jpg"),
             calib::calibrateFromImage(cube, "side", kSample / "images/cube_side.jpg")}));
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_ / "spool");
    startServer(serverConfig());
  }
  void TearDown() override { stopServer(); }

  // The host: on loopback, any free port, the store under the test's directory, untextured.
  server::ServerConfig serverConfig() const {
    server::ServerConfig c;
    c.host_id = "host-1";
    c.listen_address = "127.0.0.1";
    c.port = 0;
    c.store_dir = dir_ / "store";
    c.cameras = root_ / "cameras.json";
    c.tls = {root_ / "pki/ca.crt", root_ / "pki/host-1.crt", root_ / "pki/host-1.key", {}};
    c.textured = false;
    c.idle_timeout = 2000ms;
    c.control_socket = dir_ / "host.sock";
    return c;
  }
  void startServer(const server::ServerConfig& c) {
    store_ = std::make_unique<server::ScanStore>(c.store_dir);
    server_ = std::make_unique<server::Server>(c, *store_);
    thread_ = std::thread([this] { server_->run(); });
  }
  void stopServer() {
    if (!server_)
      return;
    server_->stop();
    thread_.join();
    server_.reset();
    store_.reset();
  }

  // A copy of the sample scan under a new scan id, spooled as the session spools it.
  std::string spoolScan(const fs::path& spool) {
    scan::Manifest m = scan::readManifest(root_ / "sample-scan");
    m.scan_id = scan::newScanId();
    const fs::path work = spool / (".incoming-" + m.scan_id);
    fs::copy(root_ / "sample-scan", work, fs::copy_options::recursive);
    scan::writeManifest(work, m);
    fs::rename(work, spool / m.scan_id);
    return m.scan_id;
  }

  uplink::UplinkConfig boothConfig(const std::string& id, const fs::path& spool,
                                   const std::string& pki = "pki") {
    uplink::UplinkConfig u;
    u.host = "127.0.0.1";
    u.port = server_->port();
    u.tls = {root_ / pki / "ca.crt", root_ / pki / (id + ".crt"), root_ / pki / (id + ".key"), {}};
    u.booth_id = id;
    u.spool_dir = spool;
    u.heartbeat = 300ms;
    u.idle_timeout = 2000ms;
    u.backoff_min = 50ms;
    u.backoff_max = 400ms;
    return u;
  }

  // A raw TLS client: handshakes with the given certificate (none when empty), writes
  // `bytes` and returns what the server said (its Error frame's reason) or the error.
  std::string rawClient(const std::string& pki, const std::string& cert, const std::string& bytes) {
    asio::io_context io;
    asio::ssl::context ctx(asio::ssl::context::tls_client);
    ctx.load_verify_file((root_ / "pki/ca.crt").string());
    if (!cert.empty()) {
      ctx.use_certificate_chain_file((root_ / pki / (cert + ".crt")).string());
      ctx.use_private_key_file((root_ / pki / (cert + ".key")).string(), asio::ssl::context::pem);
    }
    ctx.set_verify_mode(asio::ssl::verify_peer);
    link::TlsStream s(io, ctx);
    boost::system::error_code ec;
    s.lowest_layer().connect({asio::ip::make_address("127.0.0.1"), server_->port()}, ec);
    if (ec)
      return "connect: " + ec.message();
    s.handshake(asio::ssl::stream_base::client, ec);
    if (ec)
      return "handshake: " + ec.message();
    asio::write(s, asio::buffer(bytes), ec);
    // TLS 1.3 reports a refused client certificate only at the first read.
    wire::Header h;
    asio::read(s, asio::buffer(h), ec);
    if (ec)
      return "read: " + ec.message();
    std::vector<uint8_t> body(wire::decodeHeader(h, {}));
    asio::read(s, asio::buffer(body), ec);
    if (ec)
      return "read: " + ec.message();
    const v1::Frame f = wire::decodeBody(body);
    return f.has_error() ? "error: " + f.error().reason() : std::string(wire::kindOf(f));
  }

  static std::string frame(const v1::Frame& f) { return wire::encodeFrame(f); }
  static v1::Frame hello(const std::string& id) {
    v1::Frame f;
    f.mutable_hello()->set_booth_id(id);
    return f;
  }

  static inline fs::path root_;
  fs::path dir_;
  std::unique_ptr<server::ScanStore> store_;
  std::unique_ptr<server::Server> server_;
  std::thread thread_;
};

}  // namespace bodybooth::testing_support
