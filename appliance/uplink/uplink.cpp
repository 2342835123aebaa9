#include "appliance/uplink/uplink.hpp"

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>

#include "common/link/connection.hpp"
#include "common/log/log.hpp"
#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::uplink {
namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace v1 = wire::v1;
using asio::use_awaitable;
using Clock = std::chrono::steady_clock;

void UplinkConfig::check() const {
  auto positive = [](std::chrono::milliseconds v, const char* name) {
    if (v.count() <= 0)
      throw std::invalid_argument(std::string("uplink.") + name + " must be positive");
  };
  if (host.empty())
    throw std::invalid_argument("uplink.host is required");
  if (port == 0)
    throw std::invalid_argument("uplink.port must be 1 … 65535");
  if (spool_dir.empty())
    throw std::invalid_argument("spool_dir is required by the uplink");
  positive(heartbeat, "heartbeat_ms");
  positive(idle_timeout, "idle_timeout_ms");
  positive(ack_timeout, "ack_timeout_ms");
  positive(backoff_min, "backoff_min_ms");
  if (backoff_max < backoff_min)
    throw std::invalid_argument("uplink.backoff_max_ms must be at least uplink.backoff_min_ms");
  if (idle_timeout <= heartbeat)
    throw std::invalid_argument("uplink.idle_timeout_ms must exceed uplink.heartbeat_ms");
}

namespace {
std::string readSealed(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof())
    throw wire::WireError(file.string() + ": cannot read it");
  if (bytes.size() > wire::Limits{}.max_package_bytes)
    throw wire::WireError(file.string() + ": larger than a package may be");
  return bytes;
}
}  // namespace

std::vector<fs::path> spooledPackages(const fs::path& spool_dir) {
  std::vector<std::pair<fs::file_time_type, fs::path>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(spool_dir, ec)) {
    const std::string name = e.path().filename().string();
    if ((e.is_directory() && scan::isUuid(name)) ||
        (e.is_regular_file() && name.ends_with(kSealedSuffix) &&
         scan::isUuid(name.substr(0, name.size() - kSealedSuffix.size()))))
      found.emplace_back(e.last_write_time(), e.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  for (auto& f : found) {
    out.push_back(std::move(f.second));
  }
  return out;
}

struct Uplink::Impl {
  UplinkConfig config;
  RequestHandler handler;
  asio::ssl::context tls;
  asio::io_context io;
  std::thread thread;
  std::atomic<bool> stopping{false};
  asio::steady_timer wake_sender{io};  // Welcome, Ack, Reject or a new package
  asio::steady_timer backoff_timer{io};
  std::shared_ptr<link::Connection> conn;
  asio::ip::tcp::socket* connecting = nullptr;  // closed by stop() while connecting
  bool welcomed = false;
  std::optional<v1::Status> status;  // the latest setStatus(), io thread only
  std::function<void(v1::ScanResult)> on_result;
  std::string acked, rejected, reject_reason, deferred;
  std::chrono::milliseconds defer_wait{0};  // the host's retry_after_ms of the last deferral
  // The wait before a package is sent again after the host deferred it or the link was lost
  // before its acknowledgement: doubles per such failure, across connections (a host that
  // cannot store is not asked again at every reconnection), and ends at an acknowledgement.
  std::chrono::milliseconds delivery_backoff{0};
  Clock::time_point resend_after{};
  mutable std::mutex stats_mutex;
  UplinkStats stats;
  std::mt19937 jitter{std::random_device{}()};

  Impl(UplinkConfig c, RequestHandler h)
      : config(std::move(c)), handler(std::move(h)), tls(link::makeContext(config.tls, false)) {}

  void note(const std::string& error) {
    std::lock_guard lock(stats_mutex);
    stats.last_error = error;
  }

  asio::awaitable<void> loop();
  asio::awaitable<std::string> session();
  asio::awaitable<void> sender(std::shared_ptr<link::Connection> c);
  void onFrame(v1::Frame& frame);
  void moveAside(const fs::path& dir, const std::string& reason);
};

asio::awaitable<void> Uplink::Impl::loop() {
  auto backoff = config.backoff_min;
  while (!stopping) {
    const int before = stats.connections;
    const std::string why = co_await session();
    {
      std::lock_guard lock(stats_mutex);
      stats.connected = false;
    }
    if (stopping)
      break;
    note(why);
    BB_LOG(uplink, Warning) << "link to " << config.host << ":" << config.port << ": " << why;
    // A link that got as far as a handshake starts the backoff afresh.
    if (stats.connections != before)
      backoff = config.backoff_min;
    std::uniform_real_distribution<double> spread(0.5, 1.0);
    backoff_timer.expires_after(
        std::chrono::duration_cast<std::chrono::milliseconds>(backoff * spread(jitter)));
    boost::system::error_code ignored;
    co_await backoff_timer.async_wait(asio::redirect_error(use_awaitable, ignored));
    backoff = std::min(config.backoff_max, backoff * 2);
  }
}

asio::awaitable<std::string> Uplink::Impl::session() {
  asio::ip::tcp::socket socket(io);
  try {
    asio::ip::tcp::resolver resolver(io);
    const auto endpoints =
        co_await resolver.async_resolve(config.host, std::to_string(config.port), use_awaitable);
    asio::steady_timer connect_deadline(io, config.idle_timeout);
    connect_deadline.async_wait([&](boost::system::error_code ec) {
      if (!ec)
        socket.close();
    });
    connecting = &socket;
    co_await asio::async_connect(socket, endpoints, use_awaitable);
    connecting = nullptr;
    connect_deadline.cancel();
    socket.set_option(asio::ip::tcp::no_delay(true));
  } catch (const boost::system::system_error& e) {
    connecting = nullptr;
    co_return "cannot connect: " + e.code().message();
  }
  auto c = std::make_shared<link::Connection>(link::TlsStream(std::move(socket), tls),
                                              wire::Limits{}, config.idle_timeout);
  conn = c;
  welcomed = false;
  acked.clear();
  rejected.clear();
  deferred.clear();
  v1::Frame hello;
  hello.mutable_hello()->set_booth_id(config.booth_id);
  hello.mutable_hello()->set_software(std::string("bodyboothd ") + BODYBOOTH_VERSION);
  c->send(hello);
  asio::co_spawn(io, sender(c), asio::detached);
  std::string why =
      co_await c->run(asio::ssl::stream_base::client, [this](v1::Frame& frame) { onFrame(frame); });
  conn.reset();
  wake_sender.cancel();
  co_return why;
}

void Uplink::Impl::onFrame(v1::Frame& frame) {
  switch (frame.body_case()) {
    case v1::Frame::kWelcome: {
      welcomed = true;
      std::lock_guard lock(stats_mutex);
      stats.connected = true;
      ++stats.connections;
      BB_LOG(uplink, Info) << "connected to host " << frame.welcome().host_id() << " ("
                           << frame.welcome().software() << ")";
      if (status) {
        v1::Frame f;
        *f.mutable_booth_status() = *status;
        conn->send(f);
      }
      break;
    }
    case v1::Frame::kAck:
      acked = frame.ack().scan_id();
      if (frame.ack().erased()) {
        BB_LOG(uplink, Info) << "scan " << acked
                             << " was erased at the host: it is not stored again, and goes here";
      }
      break;
    case v1::Frame::kReject:
      rejected = frame.reject().scan_id();
      reject_reason = frame.reject().reason();
      break;
    case v1::Frame::kDefer:
      deferred = frame.defer().scan_id();
      defer_wait = std::chrono::milliseconds(frame.defer().retry_after_ms());
      note(frame.defer().reason());
      break;
    case v1::Frame::kHeartbeat:
      return;
    case v1::Frame::kScanResult:
      if (on_result)
        on_result(std::move(*frame.mutable_scan_result()));
      return;
    case v1::Frame::kRequest: {
      if (!handler) {
        v1::Frame reply;
        reply.mutable_reply()->set_request_id(frame.request().request_id());
        reply.mutable_reply()->set_message("this booth takes no requests");
        conn->send(reply);
        return;
      }
      std::weak_ptr<link::Connection> weak = conn;
      auto send = [this, weak](v1::Frame f) {
        asio::post(io, [weak, f = std::move(f)] {
          if (auto c = weak.lock())
            c->send(f);
        });
      };
      handler(frame.request(), {[send](v1::Reply r) {
                                  v1::Frame reply;
                                  *reply.mutable_reply() = std::move(r);
                                  send(std::move(reply));
                                },
                                send});
      return;
    }
    case v1::Frame::kError:
      conn->close("the host closed the link: " + frame.error().reason());
      return;
    default:
      conn->fail("unexpected " + std::string(wire::kindOf(frame)) + " frame from the host");
      return;
  }
  wake_sender.cancel();
}

void Uplink::Impl::moveAside(const fs::path& dir, const std::string& reason) {
  const fs::path aside = config.spool_dir / "rejected";
  std::error_code ec;
  fs::create_directories(aside, ec);
  fs::rename(dir, aside / dir.filename(), ec);
  if (!ec) {
    scan::writeFileAtomic(aside / (dir.filename().string() + ".reason"), reason + "\n");
    scan::syncDirectory(config.spool_dir);
  }
  BB_LOG(uplink, Error) << "scan package " << dir.filename().string() << " set aside in "
                        << aside.string() << ": " << reason;
  std::lock_guard lock(stats_mutex);
  ++stats.rejected;
}

asio::awaitable<void> Uplink::Impl::sender(std::shared_ptr<link::Connection> c) {
  auto last_sent = Clock::now();
  auto heartbeat = [&] {
    if (Clock::now() - last_sent >= config.heartbeat) {
      v1::Frame hb;
      hb.mutable_heartbeat()->set_sent_unix_ms(
          static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count()));
      c->send(hb);
      last_sent = Clock::now();
    }
  };
  // Sleeps until woken (a frame, a new package) or the next heartbeat is due.
  auto nap = [&](Clock::time_point until = Clock::time_point::max()) -> asio::awaitable<void> {
    wake_sender.expires_at(std::min(until, last_sent + config.heartbeat));
    boost::system::error_code ignored;
    co_await wake_sender.async_wait(asio::redirect_error(use_awaitable, ignored));
  };
  while (c->open() && !welcomed) {
    co_await nap();
    heartbeat();
  }
  while (c->open() && !stopping) {
    const auto packages = spooledPackages(config.spool_dir);
    if (packages.empty() || Clock::now() < resend_after) {
      co_await nap(packages.empty() ? Clock::time_point::max() : resend_after);
      heartbeat();
      continue;
    }
    const fs::path dir = packages.front();
    const bool sealed = fs::is_regular_file(dir);
    const std::string id = sealed ? dir.filename().string().substr(0, 36) : dir.filename().string();
    v1::Frame frame;
    try {
      if (sealed) {
        frame.mutable_package()->set_scan_id(id);
        frame.mutable_package()->set_sealed(readSealed(dir));
      } else {
        *frame.mutable_package() = wire::packScanDir(dir);
      }
      if (frame.package().scan_id() != id)
        throw wire::WireError("its manifest names scan " + frame.package().scan_id());
    } catch (const std::exception& e) {
      moveAside(dir, std::string("cannot be sent: ") + e.what());
      continue;
    }
    const auto t0 = Clock::now();
    c->send(frame);
    last_sent = Clock::now();
    deferred.clear();
    while (c->open() && acked != id && rejected != id && deferred != id) {
      if (Clock::now() - t0 > config.ack_timeout) {
        c->close("no acknowledgement of scan " + id + " within " +
                 std::to_string(config.ack_timeout.count()) + " ms");
        break;
      }
      co_await nap();
      heartbeat();
    }
    if (acked == id) {
      delivery_backoff = std::chrono::milliseconds(0);
      BB_LOG(uplink, Info)
          << "scan " << id << " delivered in "
          << std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count()
          << " ms";
      // Delivered: the booth keeps no copy of the person's images. Counted once it is gone.
      std::error_code ec;
      fs::remove_all(dir, ec);
      scan::syncDirectory(config.spool_dir);
      std::lock_guard lock(stats_mutex);
      ++stats.uploaded;
    } else if (rejected == id) {
      moveAside(dir, "rejected by the host: " + reject_reason);
    } else if (!stopping) {
      // Deferred, or the link was lost first: not again before the host's time nor before
      // this booth's own backoff.
      delivery_backoff = std::clamp(delivery_backoff * 2, config.backoff_min, config.backoff_max);
      std::uniform_real_distribution<double> spread(0.5, 1.0);
      const auto own =
          std::chrono::duration_cast<std::chrono::milliseconds>(delivery_backoff * spread(jitter));
      const auto wait = deferred == id ? std::max(defer_wait, own) : own;
      resend_after = Clock::now() + wait;
      BB_LOG(uplink, Warning) << "scan " << id << " not delivered"
                              << (deferred == id ? " (the host deferred it)" : "")
                              << "; sending it again in " << wait.count() << " ms";
      {
        std::lock_guard lock(stats_mutex);
        ++stats.deferred;
      }
    }
  }
}

Uplink::Uplink(UplinkConfig config, RequestHandler handler) {
  config.check();
  impl_ = std::make_unique<Impl>(std::move(config), std::move(handler));
}

Uplink::~Uplink() {
  stop();
}

void Uplink::start() {
  if (impl_->thread.joinable())
    return;
  impl_->stopping = false;
  asio::co_spawn(impl_->io, impl_->loop(), asio::detached);
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void Uplink::stop() {
  if (!impl_ || !impl_->thread.joinable())
    return;
  asio::post(impl_->io, [this] {
    impl_->stopping = true;
    impl_->backoff_timer.cancel();
    if (impl_->connecting)
      impl_->connecting->close();
    if (impl_->conn)
      impl_->conn->close("the booth is stopping");
  });
  impl_->thread.join();
  impl_->io.restart();
}

void Uplink::wake() {
  asio::post(impl_->io, [this] { impl_->wake_sender.cancel(); });
}

void Uplink::onResult(std::function<void(v1::ScanResult)> handler) {
  impl_->on_result = std::move(handler);
}

void Uplink::setStatus(v1::Status status) {
  asio::post(impl_->io, [this, s = std::move(status)] {
    impl_->status = s;
    if (impl_->conn && impl_->welcomed) {
      v1::Frame f;
      *f.mutable_booth_status() = s;
      impl_->conn->send(f);
    }
  });
}

UplinkStats Uplink::stats() const {
  std::lock_guard lock(impl_->stats_mutex);
  return impl_->stats;
}

}  // namespace bodybooth::uplink
