#include "host/server/server.hpp"

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <chrono>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/link/framed.hpp"
#include "common/link/listener.hpp"
#include "common/log/log.hpp"
#include "common/scan/manifest.hpp"
#include "common/seal/seal.hpp"
#include "common/wire/package.hpp"
#include "host/pipeline/reconstruct_scan.hpp"

namespace bodybooth::server {
namespace fs = std::filesystem;
using asio::use_awaitable;
namespace v1 = wire::v1;

namespace {
// A tracking run whose booth sends no frame (nor its end) for this long is given up.
constexpr std::chrono::seconds kTrackingSilence{30};
// Frames from a peer that has not yet been identified: a hello is a few dozen bytes.
constexpr wire::Limits kBeforeHello{.max_frame_bytes = 64u << 10};
}  // namespace

struct Server::Booth {
  std::string id;
  std::shared_ptr<link::Connection> conn;
  bool storing = false;  // one package at a time: the booth waits for each acknowledgement
  std::optional<v1::Status> status;  // as the booth last pushed it
};

// The console's view of the booths: the server's own, on its io thread.
class Server::ConsoleBooths : public web::Booths {
 public:
  explicit ConsoleBooths(Server& s) : s_(s) {}
  std::vector<std::string> online() override {
    std::vector<std::string> ids;
    for (const auto& [id, booth] : s_.booths_)
      ids.push_back(id);
    return ids;
  }
  std::optional<v1::Status> status(const std::string& id) override {
    const auto it = s_.booths_.find(id);
    if (it == s_.booths_.end())
      return std::nullopt;
    return it->second->status;
  }
  asio::awaitable<v1::ControlReply> request(v1::BoothRequest request,
                                            std::chrono::seconds limit) override {
    co_return co_await s_.relay(request, limit);
  }

 private:
  Server& s_;
};

Server::Server(ServerConfig config, ScanStore& store)
    : config_(std::move(config)),
      store_(store),
      tls_(link::makeContext(config_.tls, true)),
      acceptor_(io_),
      store_pool_(2),
      store_retry_(config_.retry_first) {
  if (config_.workers > 0) {
    cameras_ = camera::readCameras(config_.cameras);
    calibration_id_ = camera::readCalibrationId(config_.cameras);
  }
  // (Its port file is written last, once everything is ready.)
  port_ = link::listen(acceptor_, asio::ip::make_address(config_.listen_address), config_.port, {},
                       "booth link");
  if (!config_.control_socket.empty()) {
    std::error_code ignored;
    fs::remove(config_.control_socket, ignored);  // left by a server that was killed
    try {
      control_.emplace(io_,
                       asio::local::stream_protocol::endpoint(config_.control_socket.string()));
    } catch (const boost::system::system_error& e) {
      throw std::runtime_error("control socket " + config_.control_socket.string() + ": " +
                               e.code().message());
    }
    fs::permissions(config_.control_socket, fs::perms::owner_read | fs::perms::owner_write |
                                                fs::perms::group_read | fs::perms::group_write);
  }
  if (config_.web.enabled) {
    console_booths_ = std::make_unique<ConsoleBooths>(*this);
    config_.web.cameras = config_.cameras;
    console_ =
        std::make_unique<web::Console>(io_, config_.web, config_.tls, store_, *console_booths_);
  }
  if (!config_.port_file.empty()) {
    std::ofstream(config_.port_file) << port_ << "\n";
  }
}

uint16_t Server::webPort() const {
  return console_ ? console_->port() : 0;
}

Server::~Server() {
  stop();
  if (control_) {
    std::error_code ignored;
    fs::remove(config_.control_socket, ignored);
  }
  for (auto& t : workers_) {
    if (t.joinable())
      t.join();
  }
  store_pool_.join();
}

void Server::stop() {
  {
    std::lock_guard lock(work_mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  io_.stop();
}

void Server::reload() {
  asio::post(io_, [this] { reloadTls(); });
}

void Server::reloadTls() {
  try {
    tls_ = link::makeContext(config_.tls, true);
  } catch (const std::exception& e) {
    BB_LOG(server, Error) << "reload: " << e.what() << "; the TLS files in use are kept";
    return;
  }
  BB_LOG(server, Info) << "reload: TLS files read again"
                       << (config_.tls.crl.empty()
                               ? ""
                               : ", revocation list " + config_.tls.crl.string());
  if (config_.tls.crl.empty())
    return;
  for (const auto& [id, booth] : booths_) {
    try {
      if (link::peerRevoked(booth->conn->stream(), config_.tls.crl)) {
        BB_LOG(server, Warning) << "booth " << id << ": its certificate is revoked; link closed";
        booth->conn->fail("the booth's certificate is revoked");
      }
    } catch (const std::exception& e) {
      BB_LOG(server, Error) << "reload: " << e.what();
      return;
    }
  }
}

void Server::run() {
  for (int i = 0; i < config_.workers; ++i) {
    workers_.emplace_back([this] { reconstructLoop(); });
  }
  asio::co_spawn(io_, accept(), asio::detached);
  if (config_.retention.any())
    asio::co_spawn(io_, sweepLoop(), asio::detached);
  if (control_)
    asio::co_spawn(io_, acceptControl(), asio::detached);
  if (console_)
    console_->start();
  BB_LOG(server, Info) << "serving booths on " << config_.listen_address << ":" << port_
                       << ", store " << store_.root().string();
  io_.run();
  stop();
  for (auto& t : workers_) {
    t.join();
  }
  workers_.clear();
}

asio::awaitable<void> Server::accept() {
  while (!stopping_) {
    asio::ip::tcp::socket socket = co_await acceptor_.async_accept(use_awaitable);
    boost::system::error_code ec;
    const auto ep = socket.remote_endpoint(ec);
    if (ec)
      continue;  // gone already
    const std::string address = ep.address().to_string();
    // Bounded before the TLS handshake costs anything: in all, and per address.
    if (connections_ >= config_.max_connections ||
        per_address_[address] >= config_.max_connections_per_address) {
      BB_LOG(server, Warning) << "connection from " << address << " refused: "
                              << (connections_ >= config_.max_connections
                                      ? std::to_string(connections_) + " connections in all"
                                      : std::to_string(per_address_[address]) +
                                            " connections from that address")
                              << " already";
      socket.close(ec);
      continue;
    }
    socket.set_option(asio::ip::tcp::no_delay(true), ec);
    // Until it has said who it is, a peer may send only small frames.
    auto conn = std::make_shared<link::Connection>(link::TlsStream(std::move(socket), tls_),
                                                   kBeforeHello, config_.idle_timeout);
    asio::co_spawn(io_, serve(conn), asio::detached);
  }
}

asio::awaitable<void> Server::serve(std::shared_ptr<link::Connection> conn) {
  std::string remote = "?", address;
  boost::system::error_code ec;
  const auto ep = conn->stream().lowest_layer().remote_endpoint(ec);
  if (!ec) {
    address = ep.address().to_string();
    remote = address + ":" + std::to_string(ep.port());
  }
  ++connections_;
  ++per_address_[address];
  std::shared_ptr<Booth> booth;
  const std::string why = co_await conn->run(asio::ssl::stream_base::server, [&, this](
                                                                                 v1::Frame& frame) {
    if (!booth) {
      // The first frame says who is calling; its certificate must agree.
      if (frame.body_case() != v1::Frame::kHello) {
        conn->fail("the first frame must be hello, not " + std::string(wire::kindOf(frame)));
        return;
      }
      const std::string& id = frame.hello().booth_id();
      if (id.empty() || id != conn->peer()) {
        conn->fail("booth id \"" + id + "\" does not match its certificate (CN \"" + conn->peer() +
                   "\")");
        return;
      }
      if (auto old = booths_.find(id); old != booths_.end())
        old->second->conn->close("replaced by a new connection from the same booth");
      booth = std::make_shared<Booth>(Booth{id, conn, false, std::nullopt});
      booths_[id] = booth;
      if (console_)
        console_->boothsChanged();
      conn->setLimits(wire::Limits{});  // scan packages from here on
      v1::Frame welcome;
      welcome.mutable_welcome()->set_host_id(config_.host_id);
      welcome.mutable_welcome()->set_software(std::string("bodybooth-host ") + BODYBOOTH_VERSION);
      conn->send(welcome);
      BB_LOG(server, Info) << "booth " << id << " connected from " << remote;
      return;
    }
    onFrame(booth, frame);
  });
  // (Not in a destructor: a server destroyed with links open destroys this frame after the
  // counts.)
  --connections_;
  if (--per_address_[address] <= 0)
    per_address_.erase(address);
  if (booth) {
    if (auto it = booths_.find(booth->id); it != booths_.end() && it->second == booth)
      booths_.erase(it);
    if (console_)
      console_->boothsChanged();
    for (auto& [id, pending] : pending_) {
      if (pending->booth_id == booth->id) {
        pending->extended = false;  // no more frames will come: stop waiting now
        pending->answered->cancel();
      }
    }
    BB_LOG(server, Info) << "booth " << booth->id << " disconnected: " << why;
  } else {
    BB_LOG(server, Warning) << "connection from " << remote << " refused: " << why;
  }
}

void Server::onFrame(const std::shared_ptr<Booth>& booth, v1::Frame& frame) {
  switch (frame.body_case()) {
    case v1::Frame::kHeartbeat:
      booth->conn->send(frame);  // echoed: the booth's watchdog needs frames too
      return;
    case v1::Frame::kPackage: {
      if (booth->storing) {
        booth->conn->fail("a second package before the first was acknowledged");
        return;
      }
      try {
        // A sealed package is opened and checked on the store's threads.
        if (frame.package().sealed().empty())
          wire::checkPackage(frame.package());
        else if (!scan::isUuid(frame.package().scan_id()))
          throw wire::WireError("sealed package: scan id \"" +
                                frame.package().scan_id().substr(0, 64) + "\" is not a UUID");
      } catch (const wire::WireError& e) {
        BB_LOG(server, Warning) << "booth " << booth->id << ": rejected: " << e.what();
        v1::Frame reject;
        reject.mutable_reject()->set_scan_id(frame.package().scan_id());
        reject.mutable_reject()->set_reason(e.what());
        booth->conn->send(reject);
        return;
      }
      booth->storing = true;
      asio::co_spawn(io_, store(booth, std::move(*frame.mutable_package())), asio::detached);
      return;
    }
    case v1::Frame::kTrackedFrame: {
      const auto it = pending_.find(frame.tracked_frame().request_id());
      if (it == pending_.end() || it->second->booth_id != booth->id || !it->second->tracking)
        return;  // a run that was given up: its late frames are dropped
      PendingReply& p = *it->second;
      try {
        p.tracking->add(frame.tracked_frame());
      } catch (const std::exception& e) {
        BB_LOG(server, Warning) << "booth " << booth->id << ": " << e.what();
      }
      p.extended = true;
      p.answered->expires_after(kTrackingSilence);
      return;
    }
    case v1::Frame::kBoothStatus:
      booth->status = std::move(*frame.mutable_booth_status());
      if (console_)
        console_->boothsChanged();
      return;
    case v1::Frame::kReply:
      if (auto it = pending_.find(frame.reply().request_id()); it != pending_.end()) {
        it->second->reply = frame.reply();
        it->second->answered->cancel();
      }
      return;
    case v1::Frame::kError:
      BB_LOG(server, Info) << "booth " << booth->id << ": " << wire::kindOf(frame)
                           << (frame.has_error() ? ": " + frame.error().reason() : "");
      return;
    default:
      booth->conn->fail("unexpected " + std::string(wire::kindOf(frame)) + " frame");
  }
}

asio::awaitable<void> Server::store(std::shared_ptr<Booth> booth, v1::ScanPackage package) {
  auto io = co_await asio::this_coro::executor;
  std::string error;
  PutResult result = PutResult::Stored;
  co_await asio::post(store_pool_, use_awaitable);
  std::string invalid;  // the package can never be stored
  try {
    if (!package.sealed().empty()) {
      v1::ScanPackage opened =
          seal::unsealPackage(package.sealed(), config_.tls.cert, config_.tls.key);
      if (opened.scan_id() != package.scan_id())
        throw wire::WireError("sealed package " + package.scan_id() + " holds scan " +
                              opened.scan_id());
      wire::checkPackage(opened);
      package = std::move(opened);
    }
  } catch (const std::exception& e) {
    invalid = e.what();
  }
  if (invalid.empty()) {
    try {
      result = store_.put(package, booth->id);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  co_await asio::post(io, use_awaitable);
  booth->storing = false;
  if (!invalid.empty()) {
    BB_LOG(server, Warning) << "booth " << booth->id << ": rejected: " << invalid;
    v1::Frame reject;
    reject.mutable_reject()->set_scan_id(package.scan_id());
    reject.mutable_reject()->set_reason(invalid);
    booth->conn->send(reject);
    co_return;
  }
  if (!error.empty()) {
    // Not acknowledged: the booth keeps the scan and comes back when told. The wait doubles
    // while the store keeps failing, for every booth alike.
    const auto wait = store_retry_;
    store_retry_ = std::min(config_.retry_max, store_retry_ * 2);
    BB_LOG(server, Error) << "booth " << booth->id << ": " << error << "; told to come back in "
                          << wait.count() << " ms";
    v1::Frame defer;
    defer.mutable_defer()->set_scan_id(package.scan_id());
    defer.mutable_defer()->set_reason("the host cannot store the scan now: " + error);
    defer.mutable_defer()->set_retry_after_ms(static_cast<uint32_t>(wait.count()));
    booth->conn->send(defer);
    co_return;
  }
  store_retry_ = config_.retry_first;
  BB_LOG(server, Info) << "booth " << booth->id << ": scan " << package.scan_id()
                       << (result == PutResult::Stored          ? " stored"
                           : result == PutResult::AlreadyStored ? " already stored"
                                                                : " was erased here: not stored");
  v1::Frame ack;
  ack.mutable_ack()->set_scan_id(package.scan_id());
  ack.mutable_ack()->set_already_stored(result == PutResult::AlreadyStored);
  ack.mutable_ack()->set_erased(result == PutResult::Erased);
  booth->conn->send(ack);
  if (result == PutResult::Stored) {
    std::lock_guard lock(work_mutex_);
    ++work_signals_;
    work_ready_.notify_one();
  }
}

// Applies the retention policy at the start and every sweep_interval, on the store's threads.
asio::awaitable<void> Server::sweepLoop() {
  asio::steady_timer next(io_);
  while (!stopping_) {
    co_await asio::post(store_pool_, use_awaitable);
    try {
      const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
      store_.sweep(config_.retention, now);
    } catch (const std::exception& e) {
      BB_LOG(server, Error) << "retention sweep: " << e.what() << "; trying again at the next";
    }
    co_await asio::post(io_, use_awaitable);
    next.expires_after(config_.sweep_interval);
    boost::system::error_code ignored;
    co_await next.async_wait(asio::redirect_error(use_awaitable, ignored));
  }
}

asio::awaitable<void> Server::acceptControl() {
  while (!stopping_) {
    asio::local::stream_protocol::socket socket = co_await control_->async_accept(use_awaitable);
    asio::co_spawn(io_, serveControl(std::move(socket)), asio::detached);
  }
}

asio::awaitable<void> Server::serveControl(asio::local::stream_protocol::socket socket) {
  // A client that says nothing is dropped.
  asio::steady_timer deadline(io_, std::chrono::seconds(10));
  deadline.async_wait([&socket](boost::system::error_code ec) {
    if (!ec)
      socket.close();
  });
  try {
    const v1::Frame in = co_await link::readFrame(socket, wire::Limits{});
    deadline.cancel();
    v1::Frame out;
    v1::ControlReply& reply = *out.mutable_control_reply();
    if (!in.has_control_request()) {
      reply.set_message("expected a control request, got a " + std::string(wire::kindOf(in)) +
                        " frame");
    } else if (in.control_request().has_list_booths()) {
      reply.set_ok(true);
      for (const auto& [id, booth] : booths_) {
        reply.add_booths(id);
      }
    } else if (in.control_request().has_list_scans()) {
      reply.set_ok(true);
      std::vector<ScanRecord> scans;
      try {
        scans = store_.list();
      } catch (const StoreError& e) {
        reply.set_ok(false);
        reply.set_message(e.what());
      }
      for (const ScanRecord& r : scans) {
        v1::ScanSummary* s = reply.add_scans();
        s->set_scan_id(r.scan_id);
        s->set_booth_id(r.booth_id);
        s->set_status(r.status);
        s->set_error(r.error);
        s->set_received_unix_ms(r.received_unix_ms);
        s->set_flags(r.flags);
      }
    } else if (in.control_request().has_erase_scan()) {
      co_await asio::post(store_pool_, use_awaitable);
      try {
        reply.set_message(store_.erase(in.control_request().erase_scan().scan_id()));
        reply.set_ok(true);
      } catch (const std::exception& e) {
        reply.set_message(e.what());
      }
      co_await asio::post(io_, use_awaitable);
    } else if (in.control_request().has_booth()) {
      reply = co_await relay(in.control_request().booth());
    } else {
      reply.set_message("empty control request");
    }
    co_await link::writeFrame(socket, out, wire::Limits{});
  } catch (const std::exception& e) {
    BB_LOG(server, Warning) << "control socket: " << e.what();
  }
}

asio::awaitable<v1::ControlReply> Server::relay(const v1::BoothRequest& request,
                                                std::optional<std::chrono::seconds> limit) {
  v1::ControlReply reply;
  const auto it = booths_.find(request.booth_id());
  if (it == booths_.end()) {
    reply.set_message("booth " + request.booth_id() + " is not connected");
    co_return reply;
  }
  const uint64_t id = ++next_request_;
  v1::Frame frame;
  *frame.mutable_request() = request.request();
  frame.mutable_request()->set_request_id(id);
  // A scan takes its countdowns and captures; a tracking run as long as its frames keep
  // coming; anything else is quick.
  if (!limit)
    limit = request.request().has_start_scan()       ? std::chrono::seconds(180)
            : request.request().has_start_tracking() ? kTrackingSilence
                                                     : std::chrono::seconds(20);
  asio::steady_timer answered(io_, *limit);
  PendingReply pending{request.booth_id(), &answered, std::nullopt, nullptr};
  if (request.request().has_start_tracking()) {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    std::tm utc{};
    gmtime_r(&t, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
    const fs::path dir = store_.root() / "tracks" / request.booth_id() /
                         (std::string(stamp) + "-" + std::to_string(id));
    try {
      pending.tracking = std::make_unique<TrackingLog>(dir);
    } catch (const std::exception& e) {
      reply.set_message(std::string("cannot keep the angles: ") + e.what());
      co_return reply;
    }
  }
  pending_[id] = &pending;
  it->second->conn->send(frame);
  boost::system::error_code ignored;
  do {
    pending.extended = false;
    co_await answered.async_wait(asio::redirect_error(use_awaitable, ignored));
  } while (!pending.reply && pending.extended);
  pending_.erase(id);
  std::string kept;
  if (pending.tracking) {
    try {
      pending.tracking->close();
      kept = "; " + std::to_string(pending.tracking->frames()) + " frames of angles in " +
             pending.tracking->dir().string();
    } catch (const std::exception& e) {
      kept = std::string("; the angles could not be kept: ") + e.what();
    }
  }
  if (!pending.reply) {
    reply.set_message("booth " + request.booth_id() + " did not answer" +
                      (booths_.contains(request.booth_id()) ? " in time" : ": it disconnected") +
                      kept);
    co_return reply;
  }
  reply.set_ok(pending.reply->ok());
  reply.set_message(pending.reply->message() + kept);
  *reply.mutable_reply() = *pending.reply;
  co_return reply;
}

// The booth that sent a scan is told what became of it (its subject's screen shows it), if
// it is connected: a few measurements and the model's front preview, or the failure.
void Server::tellBooth(const std::string& booth_id, const std::string& scan_id,
                       const pipeline::ScanReport& report) {
  constexpr size_t kMaxPreview = 1u << 20;
  v1::Frame frame;
  v1::ScanResult& out = *frame.mutable_scan_result();
  out.set_scan_id(scan_id);
  out.set_ok(report.ok);
  out.set_error(report.error);
  const fs::path dir = store_.dirOf(scan_id);
  if (report.ok) {
    try {
      std::ifstream in(dir / "measurements.json");
      const nlohmann::json m = nlohmann::json::parse(in);
      auto& mm = *out.mutable_measurements_mm();
      if (m["lengths_mm"].contains("stature"))
        mm["stature"] = m["lengths_mm"]["stature"].get<double>();
      for (const char* girth : {"chest", "waist", "hip"}) {
        if (m["girths_mm"].contains(girth))
          mm[girth] = m["girths_mm"][girth]["value"].get<double>();
      }
    } catch (const std::exception& e) {
      BB_LOG(server, Warning) << "scan " << scan_id << ": measurements for the booth: " << e.what();
    }
    std::ifstream png(dir / "preview_model_front.png", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(png)), {});
    if (bytes.size() <= kMaxPreview)
      out.set_preview_png(std::move(bytes));
  }
  asio::post(io_, [this, booth_id, frame = std::move(frame)] {
    if (auto it = booths_.find(booth_id); it != booths_.end())
      it->second->conn->send(frame);
  });
}

void Server::pause(std::chrono::milliseconds wait) {
  std::unique_lock lock(work_mutex_);
  work_ready_.wait_for(lock, wait, [&] { return stopping_.load(); });
}

void Server::reconstructLoop() {
  pipeline::ReconstructOptions options;
  options.textured = config_.textured;
  options.calibration_id = calibration_id_;
  // A store whose index cannot be written (disk full, read-only) is tried again, the wait
  // doubling up to this; the process never ends on it.
  constexpr std::chrono::milliseconds kIndexRetryMax{30000};
  std::chrono::milliseconds index_retry{250};
  auto indexFault = [&](const std::exception& e, const std::string& doing) {
    BB_LOG(server, Error) << doing << ": " << e.what() << "; trying again in "
                          << index_retry.count() << " ms";
    pause(index_retry);
    index_retry = std::min(kIndexRetryMax, index_retry * 2);
  };
  while (!stopping_) {
    uint64_t seen = 0;
    {
      std::lock_guard lock(work_mutex_);
      seen = work_signals_;
    }
    std::optional<ScanRecord> next;
    std::optional<int64_t> due;
    try {
      next = store_.claimNext();
      if (!next)
        due = store_.nextRetryUnixMs();
    } catch (const StoreError& e) {
      indexFault(e, "claiming the next scan");
      continue;
    }
    index_retry = std::chrono::milliseconds(250);
    if (!next) {
      // Sleeps until a scan is stored after the claim above looked (none is missed), or the
      // first retrying scan is due.
      std::unique_lock lock(work_mutex_);
      auto woken = [&] { return stopping_ || work_signals_ != seen; };
      if (due) {
        const auto now = std::chrono::system_clock::now().time_since_epoch();
        const auto left = std::chrono::milliseconds(*due) -
                          std::chrono::duration_cast<std::chrono::milliseconds>(now);
        work_ready_.wait_for(lock, std::max(left, std::chrono::milliseconds(1)), woken);
      } else {
        work_ready_.wait(lock, woken);
      }
      continue;
    }
    options.booth_id = next->booth_id;
    const pipeline::ScanReport r =
        pipeline::reconstructScan(store_.dirOf(next->scan_id), cameras_, options);
    std::string flags;
    for (const std::string& f : r.flags)
      flags += (flags.empty() ? "" : "; ") + f;
    // The outcome is recorded however long the index takes to come back; a host stopped
    // meanwhile finds the scan "reconstructing" at its next start and does it again.
    const auto wait =
        std::min(config_.retry_max, config_.retry_first * (1 << std::min(next->attempts - 1, 16)));
    while (!stopping_) {
      try {
        if (r.transient)
          store_.retryLater(next->scan_id, r.error, wait);
        else
          store_.finish(next->scan_id, r.ok, r.error, flags);
        break;
      } catch (const StoreError& e) {
        indexFault(e, "scan " + next->scan_id + ": recording its outcome");
      }
    }
    for (const std::string& f : r.flags) {
      BB_LOG(server, Warning) << "scan " << next->scan_id << " flagged: " << f;
    }
    if (!r.transient)
      tellBooth(next->booth_id, next->scan_id, r);
    if (r.ok) {
      BB_LOG(server, Info) << "scan " << next->scan_id << " reconstructed in " << r.seconds
                           << " s: " << store_.dirOf(next->scan_id).string() << "/model.wrl";
    } else if (r.transient) {
      BB_LOG(server, Warning) << "scan " << next->scan_id << " (attempt " << next->attempts
                              << "): " << r.error << "; trying again in " << wait.count() << " ms";
      continue;
    } else {
      BB_LOG(server, Warning) << "scan " << next->scan_id << " failed: " << r.error;
    }
    if (config_.exit_after_scans > 0 && ++finished_ >= config_.exit_after_scans)
      asio::post(io_, [this] { stop(); });
  }
}

}  // namespace bodybooth::server
