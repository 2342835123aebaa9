#include "appliance/screen/screen.hpp"

#include <utility>  // before Asio: Boost 1.74 with GCC 12 in C++20 (DESIGN.md)

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <fstream>
#include <thread>
#include <vector>

#include "common/link/listener.hpp"
#include "common/log/log.hpp"
#include "common/web/static_files.hpp"

namespace bodybooth::screen {
namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::use_awaitable;

namespace {
// Where the appliance package installs the page (appliance/screen/CMakeLists.txt).
constexpr const char* kInstalledAssets = "/usr/share/bodybooth/screen";
constexpr int kMaxConnections = 16;  // a kiosk browser or two, on the board itself
constexpr auto kKeepAlive = std::chrono::seconds(15);
}  // namespace

struct ScreenServer::Impl : std::enable_shared_from_this<Impl> {
  explicit Impl(const ScreenConfig& c)
      : config(c), assets(c.assets.empty() ? fs::path(kInstalledAssets) : c.assets), acceptor(io) {
    const asio::ip::address address = asio::ip::make_address(config.listen_address);
    if (!address.is_loopback())
      throw std::runtime_error("screen: listen " + config.listen_address +
                               " is not a loopback address: the subject's screen is served to "
                               "the booth's own display only");
    link::listen(acceptor, address, config.port, config.port_file, "screen");
    if (!fs::is_regular_file(assets / "index.html")) {
      BB_LOG(screen, Warning) << "screen: no page in " << assets.string() << " (screen.assets)";
    }
  }

  asio::awaitable<void> accept() {
    auto self = shared_from_this();
    for (;;) {
      boost::system::error_code ec;
      asio::ip::tcp::socket socket =
          co_await acceptor.async_accept(asio::redirect_error(use_awaitable, ec));
      if (ec == asio::error::operation_aborted)
        co_return;
      if (ec)
        continue;
      if (connections >= kMaxConnections) {
        socket.close(ec);
        continue;
      }
      asio::co_spawn(io, serve(beast::tcp_stream(std::move(socket))), asio::detached);
    }
  }

  asio::awaitable<void> serve(beast::tcp_stream stream) {
    auto self = shared_from_this();
    ++connections;
    try {
      beast::flat_buffer buffer;
      for (;;) {
        http::request_parser<http::empty_body> parser;
        parser.header_limit(8 << 10);
        stream.expires_after(std::chrono::seconds(30));
        co_await http::async_read(stream, buffer, parser, use_awaitable);
        const auto& req = parser.get();
        const std::string_view target(req.target().data(), req.target().size());
        const auto names = web::splitPath(target.substr(0, target.find('?')));
        if (req.method() == http::verb::get && names.size() == 1 && names[0] == "events") {
          co_await events(stream);
          break;
        }
        const bool keep = req.keep_alive();
        const auto file =
            web::fileUnder(assets, names.empty() ? std::vector<std::string>{"index.html"} : names);
        http::response<http::file_body> res(http::status::ok, req.version());
        beast::error_code ec;
        if (req.method() == http::verb::get && file)
          res.body().open(file->c_str(), beast::file_mode::scan, ec);
        if (req.method() != http::verb::get || !file || ec) {
          http::response<http::string_body> missing(req.method() == http::verb::get
                                                        ? http::status::not_found
                                                        : http::status::method_not_allowed,
                                                    req.version());
          missing.set(http::field::content_type, "text/plain; charset=utf-8");
          missing.body() = "no such page\n";
          missing.keep_alive(keep);
          headers(missing);
          missing.prepare_payload();
          co_await http::async_write(stream, missing, use_awaitable);
        } else {
          res.set(http::field::content_type, web::contentType(*file));
          res.keep_alive(keep);
          headers(res);
          res.prepare_payload();
          co_await http::async_write(stream, res, use_awaitable);
        }
        if (!keep)
          break;
      }
    } catch (const std::exception&) {
      // The browser went away or timed out.
    }
    --connections;
  }

  template <class Response>
  static void headers(Response& r) {
    r.set(http::field::server, "bodyboothd");
    r.set(http::field::cache_control, "no-cache");
    r.set("X-Content-Type-Options", "nosniff");
    r.set("Content-Security-Policy",
          "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  }

  // The current state at once, then each new one; a comment every kKeepAlive.
  asio::awaitable<void> events(beast::tcp_stream& stream) {
    auto me = std::make_shared<Subscriber>(io);
    subscribers.push_back(me);
    struct Leave {
      Impl& impl;
      std::shared_ptr<Subscriber> me;
      ~Leave() { std::erase(impl.subscribers, me); }
    } leave{*this, me};
    const std::string head =
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
        "X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n";
    stream.expires_after(std::chrono::seconds(30));
    co_await asio::async_write(stream, asio::buffer(head), use_awaitable);
    uint64_t sent = 0;
    bool first = true;
    while (!stopping) {
      const std::string out = first || version != sent ? "event: state\ndata: " + state + "\n\n"
                                                       : std::string(": still here\n\n");
      first = false;
      sent = version;
      stream.expires_after(std::chrono::seconds(30));
      co_await asio::async_write(stream, asio::buffer(out), use_awaitable);
      stream.expires_never();
      if (version != sent)
        continue;  // it changed while this was written
      me->wake.expires_after(kKeepAlive);
      boost::system::error_code ec;
      co_await me->wake.async_wait(asio::redirect_error(use_awaitable, ec));
    }
  }

  struct Subscriber {
    explicit Subscriber(asio::io_context& io_context) : wake(io_context) {}
    asio::steady_timer wake;
  };

  ScreenConfig config;
  fs::path assets;
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor;
  std::thread thread;
  int connections = 0;
  std::vector<std::shared_ptr<Subscriber>> subscribers;
  std::string state = R"({"phase": "idle"})";
  uint64_t version = 0;
  bool stopping = false;
};

ScreenServer::ScreenServer(const ScreenConfig& config) : impl_(std::make_shared<Impl>(config)) {
  asio::co_spawn(impl_->io, impl_->accept(), asio::detached);
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
  BB_LOG(screen, Info) << "subject's screen on http://" << config.listen_address << ":" << port()
                       << "/";
}

ScreenServer::~ScreenServer() {
  asio::post(impl_->io, [impl = impl_] {
    impl->stopping = true;
    boost::system::error_code ignored;
    impl->acceptor.close(ignored);
    for (const auto& s : impl->subscribers)
      s->wake.cancel();
    impl->io.stop();
  });
  impl_->thread.join();
}

void ScreenServer::show(std::string state_json) {
  asio::post(impl_->io, [impl = impl_, s = std::move(state_json)] {
    if (s == impl->state)
      return;
    impl->state = s;
    ++impl->version;
    for (const auto& sub : impl->subscribers)
      sub->wake.cancel();
  });
}

uint16_t ScreenServer::port() const {
  return impl_->acceptor.local_endpoint().port();
}

}  // namespace bodybooth::screen
