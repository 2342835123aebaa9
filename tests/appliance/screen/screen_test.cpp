// The subject's screen server: its page and nothing outside it, each new state pushed at
// once to an open event stream, and loopback only.
#include "appliance/screen/screen.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/write.hpp>
#include <fstream>

namespace bodybooth::screen {
namespace {
namespace fs = std::filesystem;
namespace asio = boost::asio;

class ScreenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("bodybooth-screen-" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "assets/poses");
    std::ofstream(dir_ / "assets/index.html") << "<title>screen</title>";
    std::ofstream(dir_ / "assets/poses/tpose.svg") << "<svg/>";
    std::ofstream(dir_ / "secret.txt") << "not served";
    ScreenConfig c;
    c.enabled = true;
    c.port = 0;
    c.assets = dir_ / "assets";
    server_ = std::make_unique<ScreenServer>(c);
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }

  // One request on a fresh connection; the raw answer up to `until`.
  std::string get(const std::string& target, asio::ip::tcp::socket& s, const std::string& until) {
    s.connect({asio::ip::make_address("127.0.0.1"), server_->port()});
    asio::write(
        s, asio::buffer("GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"));
    boost::system::error_code ec;
    asio::read_until(s, asio::dynamic_buffer(buffer_), until, ec);
    return buffer_;
  }
  std::string get(const std::string& target) {
    asio::io_context io;
    asio::ip::tcp::socket s(io);
    buffer_.clear();
    get(target, s, "\r\n\r\n");
    boost::system::error_code ec;
    asio::read(s, asio::dynamic_buffer(buffer_), ec);  // to the end
    return buffer_;
  }

  fs::path dir_;
  std::unique_ptr<ScreenServer> server_;
  std::string buffer_;
};

TEST_F(ScreenTest, ServesItsPageAndNothingOutsideIt) {
  std::string r = get("/");
  EXPECT_NE(r.find("200 OK"), std::string::npos) << r;
  EXPECT_NE(r.find("<title>screen</title>"), std::string::npos);
  EXPECT_NE(r.find("Content-Security-Policy"), std::string::npos);
  r = get("/poses/tpose.svg");
  EXPECT_NE(r.find("image/svg+xml"), std::string::npos) << r;
  for (const char* escape : {"/../secret.txt", "/%2e%2e/secret.txt", "/poses/../../secret.txt"}) {
    r = get(escape);
    EXPECT_NE(r.find("404"), std::string::npos) << escape;
    EXPECT_EQ(r.find("not served"), std::string::npos) << escape;
  }
}

TEST_F(ScreenTest, EachNewStateIsPushedAtOnce) {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  std::string r = get("/events", s, "\n\n");
  EXPECT_NE(r.find("text/event-stream"), std::string::npos) << r;
  EXPECT_NE(r.find("event: state\ndata: {\"phase\": \"idle\"}\n\n"), std::string::npos) << r;
  server_->show(R"({"phase":"pose","step":"tpose","reason":"","countdown_ms":3000})");
  buffer_.clear();
  asio::read_until(s, asio::dynamic_buffer(buffer_), "\n\n");
  EXPECT_EQ(buffer_.substr(0, buffer_.find("\n\n") + 2),
            "event: state\ndata: {\"phase\":\"pose\",\"step\":\"tpose\",\"reason\":\"\","
            "\"countdown_ms\":3000}\n\n");
}

TEST(ScreenConfigTest, OnlyALoopbackAddressIsServed) {
  ScreenConfig c;
  c.enabled = true;
  c.port = 0;
  c.listen_address = "0.0.0.0";
  try {
    ScreenServer s(c);
    ADD_FAILURE() << "served on every address";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a loopback address"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodybooth::screen
