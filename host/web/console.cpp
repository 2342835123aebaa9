#include "host/web/console.hpp"

#include <openssl/evp.h>
#include <openssl/rand.h>
#include <sys/stat.h>

#include <yaml-cpp/yaml.h>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <variant>

#include "common/camera/camera.hpp"
#include "common/link/listener.hpp"
#include "common/log/log.hpp"
#include "common/web/static_files.hpp"
#include "host/web/password.hpp"
#include "host/web/users.hpp"

namespace bodybooth::web {
namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace http = beast::http;
namespace v1 = wire::v1;
using asio::use_awaitable;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

using Stream = beast::ssl_stream<beast::tcp_stream>;
using Request = http::request<http::string_body>;
using TextResponse = http::response<http::string_body>;
using FileResponse = http::response<http::file_body>;
// GET /api/v1/events: the connection becomes a server-sent event stream for this session.
struct EventStream {
  std::string token;
};
using Response = std::variant<TextResponse, FileResponse, EventStream>;

// Where the host package installs the pages (host/web/CMakeLists.txt).
constexpr const char* kInstalledAssets = "/usr/share/bodybooth/web";
constexpr const char* kCookie = "bb_session";
constexpr auto kSessionMax = std::chrono::hours(12);
constexpr auto kReadTimeout = std::chrono::seconds(30);
constexpr size_t kBodyLimit = 64 << 10;  // the API's bodies are a few hundred bytes
constexpr int kFreeFailures = 5;         // failed logins before the lockouts start
constexpr auto kMaxLockout = std::chrono::minutes(15);
constexpr size_t kMaxThrottled = 10000;  // keys remembered; the oldest are forgotten first
constexpr int kMaxPageSize = 500;
constexpr int kMaxConnectionsPerAddress = 16;
constexpr auto kEventKeepAlive = std::chrono::seconds(15);  // a comment when nothing changed

std::string randomHex(size_t bytes) {
  std::vector<unsigned char> b(bytes);
  if (RAND_bytes(b.data(), static_cast<int>(b.size())) != 1)
    throw std::runtime_error("no random bytes");
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (const unsigned char c : b) {
    out += kDigits[c >> 4];
    out += kDigits[c & 15];
  }
  return out;
}

// Failed logins per key (an address, a user name), as the header describes.
class Throttle {
 public:
  // How long the key is still locked out (0 = it may try).
  Clock::duration locked(const std::string& key, Clock::time_point now) const {
    const auto it = keys_.find(key);
    return it == keys_.end() || it->second.until <= now ? Clock::duration::zero()
                                                        : it->second.until - now;
  }
  void failed(const std::string& key, Clock::time_point now) {
    if (keys_.size() >= kMaxThrottled && !keys_.contains(key)) {
      auto oldest = keys_.begin();
      for (auto it = keys_.begin(); it != keys_.end(); ++it) {
        if (it->second.last < oldest->second.last)
          oldest = it;
      }
      keys_.erase(oldest);
    }
    Entry& e = keys_[key];
    if (now - e.last > kMaxLockout)
      e.failures = 0;  // long quiet: counted afresh
    e.last = now;
    if (++e.failures > kFreeFailures) {
      const int doublings = std::min(e.failures - kFreeFailures - 1, 20);
      e.until = now + std::min<Clock::duration>(std::chrono::seconds(1 << doublings), kMaxLockout);
    }
  }
  void succeeded(const std::string& key) { keys_.erase(key); }

 private:
  struct Entry {
    int failures = 0;
    Clock::time_point last{}, until{};
  };
  std::map<std::string, Entry> keys_;
};

struct Session {
  std::string user;
  Role role = Role::Viewer;
  std::string csrf;
  Clock::time_point created, last;
};

TextResponse jsonResponse(http::status status, const json& body) {
  TextResponse r(status, 11);
  r.set(http::field::content_type, "application/json");
  r.body() = body.dump();
  return r;
}

TextResponse error(http::status status, const std::string& message) {
  return jsonResponse(status, json{{"error", message}});
}

json record(const server::ScanRecord& r) {
  return json{{"scan_id", r.scan_id},
              {"booth_id", r.booth_id},
              {"status", r.status},
              {"error", r.error},
              {"received_unix_ms", r.received_unix_ms},
              {"bytes", r.bytes},
              {"attempts", r.attempts},
              {"flags", r.flags}};
}

std::string base64(const std::string& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  out.resize(static_cast<size_t>(n));
  return out;
}

// A booth's running configuration (YAML text) as JSON, for the pages: numbers and booleans
// as such, other scalars as strings.
json yamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    json out = json::object();
    for (const auto& kv : n)
      out[kv.first.as<std::string>()] = yamlToJson(kv.second);
    return out;
  }
  if (n.IsSequence()) {
    json out = json::array();
    for (const auto& item : n)
      out.push_back(yamlToJson(item));
    return out;
  }
  if (!n.IsScalar())
    return nullptr;
  const std::string v = n.Scalar();
  if (v == "true" || v == "false")
    return v == "true";
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (!v.empty() && end == v.c_str() + v.size() && n.Tag() != "!")
    return d;
  return v;
}

json readJsonFile(const fs::path& p) {
  std::ifstream in(p);
  if (!in)
    return nullptr;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return nullptr;
  }
}

}  // namespace

struct Console::Impl : std::enable_shared_from_this<Impl> {
  Impl(asio::io_context& io_context, const WebConfig& web, const link::TlsFiles& tls,
       server::ScanStore& scans, Booths& booth_links)
      : io(io_context),
        config(web),
        store(scans),
        booths(booth_links),
        tls_context(asio::ssl::context::tls_server),
        acceptor(io),
        users_file(web.users.empty() ? scans.root() / "users" : web.users),
        assets(web.assets.empty() ? fs::path(kInstalledAssets) : web.assets) {
    tls_context.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                            asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                            asio::ssl::context::no_tlsv1_1);
    try {
      tls_context.use_certificate_chain_file(tls.cert.string());
      tls_context.use_private_key_file(tls.key.string(), asio::ssl::context::pem);
    } catch (const boost::system::system_error& e) {
      throw std::runtime_error("web console: " + tls.cert.string() + " / " + tls.key.string() +
                               ": " + e.code().message());
    }
    link::listen(acceptor, asio::ip::make_address(config.listen_address), config.port,
                 config.port_file, "web console");
    if (!fs::is_regular_file(assets / "index.html")) {
      BB_LOG(web, Warning) << "web console: no pages in " << assets.string()
                           << " (web.assets); the API is served";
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
      const auto ep = socket.remote_endpoint(ec);
      if (ec)
        continue;
      const std::string address = ep.address().to_string();
      if (connections >= config.max_connections ||
          per_address[address] >= kMaxConnectionsPerAddress) {
        socket.close(ec);
        continue;
      }
      asio::co_spawn(io, serve(std::move(socket), address), asio::detached);
    }
  }

  asio::awaitable<void> serve(asio::ip::tcp::socket socket, std::string address) {
    auto self = shared_from_this();
    ++connections;
    ++per_address[address];
    Stream stream(std::move(socket), tls_context);
    try {
      beast::get_lowest_layer(stream).expires_after(kReadTimeout);
      co_await stream.async_handshake(asio::ssl::stream_base::server, use_awaitable);
      beast::flat_buffer buffer;
      for (;;) {
        http::request_parser<http::string_body> parser;
        parser.header_limit(16 << 10);
        parser.body_limit(kBodyLimit);
        beast::get_lowest_layer(stream).expires_after(kReadTimeout);
        co_await http::async_read(stream, buffer, parser, use_awaitable);
        Request req = parser.release();
        Response res = co_await handle(req, address);
        const bool keep = req.keep_alive();
        beast::get_lowest_layer(stream).expires_after(std::chrono::minutes(5));
        if (auto* text = std::get_if<TextResponse>(&res)) {
          finish(*text, req);
          co_await http::async_write(stream, *text, use_awaitable);
        } else if (auto* events = std::get_if<EventStream>(&res)) {
          co_await streamEvents(stream, events->token);
          break;
        } else {
          auto& file = std::get<FileResponse>(res);
          finish(file, req);
          co_await http::async_write(stream, file, use_awaitable);
        }
        if (!keep)
          break;
      }
      boost::system::error_code ignored;
      co_await stream.async_shutdown(asio::redirect_error(use_awaitable, ignored));
    } catch (const std::exception&) {
      // A browser that went away, timed out or spoke no TLS: nothing to answer.
    }
    --connections;
    if (--per_address[address] <= 0)
      per_address.erase(address);
  }

  template <class Body>
  void finish(http::response<Body>& r, const Request& req) {
    r.version(req.version());
    r.keep_alive(req.keep_alive());
    r.set(http::field::server, "bodybooth-host");
    r.set(http::field::strict_transport_security, "max-age=31536000");
    r.set("X-Content-Type-Options", "nosniff");
    r.set("Referrer-Policy", "no-referrer");
    r.set("Content-Security-Policy",
          "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; "
          "frame-ancestors 'none'; form-action 'self'");
    if (r.find(http::field::cache_control) == r.end())
      r.set(http::field::cache_control, "no-store");
    r.prepare_payload();
  }

  // Runs `f` on the console's worker threads (passwords, the index, files) and comes back.
  template <class F>
  asio::awaitable<std::invoke_result_t<F>> offload(F f) {
    co_await asio::post(work, use_awaitable);
    std::exception_ptr failure;
    std::optional<std::invoke_result_t<F>> out;
    try {
      out.emplace(f());
    } catch (...) {
      failure = std::current_exception();
    }
    co_await asio::post(io, use_awaitable);
    if (failure)
      std::rethrow_exception(failure);
    co_return std::move(*out);
  }

  const std::map<std::string, User>& currentUsers() {
    struct stat st {};
    const int64_t stamp = ::stat(users_file.c_str(), &st) == 0
                              ? st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec + st.st_size
                              : -1;
    if (stamp != users_stamp) {
      try {
        users = readUsers(users_file);
      } catch (const std::exception& e) {
        BB_LOG(web, Error) << e.what() << "; nobody can log in until it is fixed";
        users.clear();
      }
      users_stamp = stamp;
    }
    return users;
  }

  // The request's session, if it has a live one whose user still has that role.
  Session* sessionOf(const Request& req, std::string* token_out = nullptr) {
    const auto cookies = req.find(http::field::cookie);
    if (cookies == req.end())
      return nullptr;
    const std::string_view c(cookies->value().data(), cookies->value().size());
    const std::string key = std::string(kCookie) + "=";
    std::string token;
    for (size_t at = 0; at < c.size();) {
      while (at < c.size() && c[at] == ' ')
        ++at;
      const size_t end = std::min(c.find(';', at), c.size());
      if (c.substr(at, key.size()) == key)
        token = std::string(c.substr(at + key.size(), end - at - key.size()));
      at = end + 1;
    }
    Session* s = live(token);
    if (!s)
      return nullptr;
    s->last = Clock::now();
    if (token_out)
      *token_out = token;
    return s;
  }

  // The session of `token` while it lasts (its idle time, its age, its user and role);
  // an ended one is forgotten. An event stream counts as use.
  Session* live(const std::string& token) {
    const auto it = sessions.find(token);
    if (token.empty() || it == sessions.end())
      return nullptr;
    const auto now = Clock::now();
    const auto& known = currentUsers();
    const auto user = known.find(it->second.user);
    if (now - it->second.last > config.session_idle || now - it->second.created > kSessionMax ||
        user == known.end() || user->second.role != it->second.role) {
      sessions.erase(it);
      return nullptr;
    }
    return &it->second;
  }

  // A state-changing call must come from the console's own pages.
  std::optional<TextResponse> crossSite(const Request& req, const Session* s) const {
    const auto origin = req.find(http::field::origin);
    const auto host = req.find(http::field::host);
    if (origin != req.end() &&
        (host == req.end() || origin->value() != "https://" + std::string(host->value())))
      return error(http::status::forbidden, "the request comes from another site (Origin " +
                                                std::string(origin->value()) + ")");
    if (s) {
      const auto token = req.find("X-CSRF-Token");
      if (token == req.end() || token->value() != s->csrf)
        return error(http::status::forbidden,
                     "missing or wrong X-CSRF-Token (the session's csrf_token)");
    }
    return std::nullopt;
  }

  asio::awaitable<Response> handle(const Request& req, const std::string& address) {
    const std::string_view target(req.target().data(), req.target().size());
    const size_t q = target.find('?');
    const std::vector<std::string> path = splitPath(target.substr(0, q));
    const auto query =
        parseQuery(q == std::string_view::npos ? std::string_view{} : target.substr(q + 1));
    try {
      if (path.size() < 2 || path[0] != "api" || path[1] != "v1")
        co_return page(req, path);
      co_return co_await api(req, std::vector<std::string>(path.begin() + 2, path.end()), query,
                             address);
    } catch (const std::exception& e) {
      BB_LOG(web, Error) << req.method_string() << " " << target << ": " << e.what();
      co_return error(http::status::internal_server_error, e.what());
    }
  }

  Response page(const Request& req, const std::vector<std::string>& path) {
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return error(http::status::method_not_allowed, "the pages are only read");
    const std::vector<std::string> names =
        path.empty() ? std::vector<std::string>{"index.html"} : path;
    const auto file = fileUnder(assets, names);
    if (!file)
      return error(http::status::not_found, "no page " + std::string(req.target()));
    Response r = sendFile(*file, false);
    if (auto* f = std::get_if<FileResponse>(&r))
      f->set(http::field::cache_control, "no-cache");
    return r;
  }

  Response sendFile(const fs::path& p, bool download) {
    FileResponse r(http::status::ok, 11);
    beast::error_code ec;
    r.body().open(p.c_str(), beast::file_mode::scan, ec);
    if (ec)
      return error(http::status::not_found, p.filename().string() + ": " + ec.message());
    r.set(http::field::content_type, contentType(p));
    if (download)
      r.set(http::field::content_disposition,
            "attachment; filename=\"" + p.filename().string() + "\"");
    return r;
  }

  asio::awaitable<Response> api(const Request& req, const std::vector<std::string>& path,
                                const std::map<std::string, std::string>& query,
                                const std::string& address) {
    const http::verb m = req.method();
    if (path.size() == 1 && path[0] == "session" && m == http::verb::post)
      co_return co_await login(req, address);
    std::string token;
    Session* s = sessionOf(req, &token);
    if (!s)
      co_return error(http::status::unauthorized, "log in first (POST /api/v1/session)");
    const bool changes = m != http::verb::get && m != http::verb::head;
    if (changes) {
      if (auto refused = crossSite(req, s))
        co_return *refused;
    }
    auto need = [&](Role r) -> std::optional<TextResponse> {
      if (s->role >= r)
        return std::nullopt;
      return error(http::status::forbidden, "user " + s->user + " (" + roleName(s->role) +
                                                ") may not do this: it needs the " + roleName(r) +
                                                " role");
    };
    const size_t n = path.size();
    if (n == 1 && path[0] == "session") {
      if (m == http::verb::get)
        co_return sessionJson(*s);
      if (m == http::verb::delete_) {
        sessions.erase(token);
        broadcast();  // its event streams end now
        TextResponse r(http::status::no_content, 11);
        r.set(http::field::set_cookie, std::string(kCookie) +
                                           "=; Path=/; Max-Age=0; HttpOnly; Secure; "
                                           "SameSite=Strict");
        co_return r;
      }
    }
    if (n == 1 && path[0] == "events" && m == http::verb::get)
      co_return EventStream{token};
    if (n >= 1 && path[0] == "booths") {
      if (n == 1 && m == http::verb::get)
        co_return co_await listBooths();
      if (n == 2 && m == http::verb::get)
        co_return co_await boothStatus(path[1]);
      if (n == 3 && path[2] == "scan" && m == http::verb::post) {
        if (auto refused = need(Role::Operator))
          co_return *refused;
        v1::BoothRequest b;
        b.set_booth_id(path[1]);
        b.mutable_request()->mutable_start_scan();
        BB_LOG(web, Info) << "user " << s->user << " starts a scan on booth " << path[1];
        co_return co_await relay(std::move(b), std::chrono::seconds(180));
      }
      if (n == 3 && path[2] == "preview" && m == http::verb::post) {
        if (auto refused = need(Role::Operator))
          co_return *refused;
        const json body = json::parse(req.body(), nullptr, false);
        if (!body.is_object() || !body.value("key", json("")).is_string() ||
            !body.value("value", json("")).is_string())
          co_return error(http::status::bad_request,
                          "the body must be {\"key\": \"segmentation.chroma_threshold\", "
                          "\"value\": \"<YAML text>\"} (both may be empty: the running values)");
        v1::BoothRequest b;
        b.set_booth_id(path[1]);
        b.mutable_request()->mutable_preview()->set_key(body.value("key", ""));
        b.mutable_request()->mutable_preview()->set_value(body.value("value", ""));
        co_return co_await preview(std::move(b));
      }
      if (n == 4 && path[2] == "parameters" && m == http::verb::put) {
        if (auto refused = need(Role::Operator))
          co_return *refused;
        json body = json::parse(req.body(), nullptr, false);
        if (!body.is_object() || !body.contains("value") || !body["value"].is_string())
          co_return error(http::status::bad_request,
                          "the body must be {\"value\": \"<YAML text of the value>\"}");
        v1::BoothRequest b;
        b.set_booth_id(path[1]);
        b.mutable_request()->mutable_set_parameter()->set_key(path[3]);
        b.mutable_request()->mutable_set_parameter()->set_value(body["value"].get<std::string>());
        BB_LOG(web, Info) << "user " << s->user << " sets " << path[3] << " = "
                          << body["value"].get<std::string>() << " on booth " << path[1];
        co_return co_await relay(std::move(b), std::chrono::seconds(20));
      }
    }
    if (n == 1 && path[0] == "calibration" && m == http::verb::get)
      co_return co_await calibration();
    if (n == 3 && path[0] == "calibration" && path[1] == "marks" && m == http::verb::get) {
      const auto file = co_await offload([&]() -> std::optional<fs::path> {
        const json cams = readJsonFile(config.cameras);
        if (!cams.is_object() || !cams.contains("cameras") || !cams["cameras"].contains(path[2]))
          return std::nullopt;
        const fs::path marks = camera::marksImagePath(config.cameras, path[2]);
        return fs::is_regular_file(marks) ? std::optional(marks) : std::nullopt;
      });
      if (!file)
        co_return error(http::status::not_found, "no marks image of camera " + path[2] +
                                                     " beside " + config.cameras.string());
      co_return sendFile(*file, false);
    }
    if (n >= 1 && path[0] == "scans") {
      if (n == 1 && m == http::verb::get)
        co_return co_await listScans(query);
      if (n == 2 && m == http::verb::get)
        co_return co_await scanDetail(path[1]);
      if (n == 2 && m == http::verb::delete_) {
        if (auto refused = need(Role::Admin))
          co_return *refused;
        co_return co_await eraseScan(path[1], s->user);
      }
      if (n >= 4 && path[2] == "files" && m == http::verb::get)
        co_return co_await scanFile(path[1], std::vector<std::string>(path.begin() + 3, path.end()),
                                    query.contains("download"));
    }
    co_return error(http::status::not_found, std::string(req.method_string()) + " " +
                                                 std::string(req.target()) +
                                                 ": no such call (docs/console.md lists them)");
  }

  TextResponse sessionJson(const Session& s) {
    return jsonResponse(http::status::ok,
                        json{{"user", s.user}, {"role", roleName(s.role)}, {"csrf_token", s.csrf}});
  }

  asio::awaitable<Response> login(const Request& req, const std::string& address) {
    const auto type = req.find(http::field::content_type);
    if (type == req.end() || type->value().substr(0, 16) != "application/json")
      co_return error(http::status::unsupported_media_type,
                      "the login is JSON: {\"user\": …, \"password\": …}");
    if (auto refused = crossSite(req, nullptr))
      co_return *refused;
    const json body = json::parse(req.body(), nullptr, false);
    if (!body.is_object() || !body.contains("user") || !body["user"].is_string() ||
        !body.contains("password") || !body["password"].is_string())
      co_return error(http::status::bad_request,
                      "the body must be {\"user\": \"…\", \"password\": \"…\"}");
    const std::string name = body["user"], password = body["password"];
    const std::string by_address = "address " + address, by_user = "user " + name;
    const auto now = Clock::now();
    const auto wait = std::max(throttle.locked(by_address, now), throttle.locked(by_user, now));
    if (wait > Clock::duration::zero()) {
      const auto seconds = std::chrono::ceil<std::chrono::seconds>(wait).count();
      TextResponse r =
          error(http::status::too_many_requests,
                "too many failed logins: try again in " + std::to_string(seconds) + " s");
      r.set(http::field::retry_after, std::to_string(seconds));
      co_return r;
    }
    // Copied before the check: the users may be read again meanwhile. An unknown name costs
    // as long as a wrong password.
    const auto& known = currentUsers();
    const auto it = known.find(name);
    const bool exists = it != known.end();
    const std::string hash = exists ? it->second.hash : decoy_hash;
    const Role role = exists ? it->second.role : Role::Viewer;
    const bool ok = co_await offload([&] { return verifyPassword(password, hash); }) && exists;
    if (!ok) {
      throttle.failed(by_address, Clock::now());
      throttle.failed(by_user, Clock::now());
      BB_LOG(web, Warning) << "failed login as \"" << name.substr(0, 64) << "\" from " << address;
      co_return error(http::status::unauthorized, "wrong user name or password");
    }
    throttle.succeeded(by_user);
    throttle.succeeded(by_address);
    const std::string token = randomHex(32);
    Session s{name, role, randomHex(32), Clock::now(), Clock::now()};
    TextResponse r = sessionJson(s);
    sessions[token] = std::move(s);
    r.set(http::field::set_cookie, std::string(kCookie) + "=" + token +
                                       "; Path=/; HttpOnly; Secure; SameSite=Strict; Max-Age=" +
                                       std::to_string(kSessionMax / std::chrono::seconds(1)));
    BB_LOG(web, Info) << "user " << name << " (" << roleName(role) << ") logged in from "
                      << address;
    co_return r;
  }

  asio::awaitable<Response> relay(v1::BoothRequest b, std::chrono::seconds limit) {
    const std::string id = b.booth_id();
    const auto online = booths.online();
    if (std::find(online.begin(), online.end(), id) == online.end())
      co_return error(http::status::conflict, "booth " + id + " is not connected");
    const v1::ControlReply r = co_await booths.request(std::move(b), limit);
    json out{{"ok", r.ok()}, {"message", r.message()}};
    if (!r.ok())
      co_return jsonResponse(http::status::unprocessable_entity,
                             json{{"error", r.message()}, {"booth_id", id}});
    co_return jsonResponse(http::status::ok, out);
  }

  // The server's camera file: per camera its RMS, focal length, the OpenCV cross-check and
  // every mark's residual, and whether its marks image is there.
  asio::awaitable<Response> calibration() {
    const json out = co_await offload([&] {
      json cams = readJsonFile(config.cameras);
      if (!cams.is_object() || !cams.contains("cameras"))
        return json(nullptr);
      json list = json::object();
      for (auto& [name, c] : cams["cameras"].items()) {
        list[name] = json{
            {"rms_px", c.value("rms_px", 0.0)},
            {"f_px", c["K"][0][0]},
            {"image_size", c["image_size"]},
            {"centre_world", c["centre_world"]},
            {"opencv_check", c["opencv_check"]},
            {"residuals_px", c["residuals_px"]},
            {"marks_image", fs::is_regular_file(camera::marksImagePath(config.cameras, name))}};
      }
      std::string id;
      try {
        id = camera::readCalibrationId(config.cameras);
      } catch (const std::exception&) {
        id.clear();  // shown without one
      }
      return json{{"file", config.cameras.string()}, {"calibration_id", id}, {"cameras", list}};
    });
    if (out.is_null())
      co_return error(http::status::not_found,
                      "no camera file at " + config.cameras.string() +
                          " (bodybooth-host calibrate writes it; host.yaml `cameras`)");
    co_return jsonResponse(http::status::ok, out);
  }

  asio::awaitable<Response> preview(v1::BoothRequest b) {
    const std::string id = b.booth_id();
    const auto online = booths.online();
    if (std::find(online.begin(), online.end(), id) == online.end())
      co_return error(http::status::conflict, "booth " + id + " is not connected");
    const v1::ControlReply r = co_await booths.request(std::move(b), std::chrono::seconds(60));
    if (!r.ok())
      co_return jsonResponse(http::status::unprocessable_entity,
                             json{{"error", r.message()}, {"booth_id", id}});
    json views = json::array();
    for (const v1::PreviewView& v : r.reply().preview().views()) {
      views.push_back(json{
          {"view", v.view()},
          {"error", v.error()},
          {"overlay",
           v.overlay_jpeg().empty() ? "" : "data:image/jpeg;base64," + base64(v.overlay_jpeg())}});
    }
    co_return jsonResponse(
        http::status::ok,
        json{{"ok", true},
             {"message", r.message()},
             {"views", views},
             {"manifest", json::parse(r.reply().preview().manifest_json(), nullptr, false)}});
  }

  static json statusJson(const v1::Status& st) {
    json vision = json::object();
    for (const auto& [key, value] : st.vision())
      vision[key] = value;
    return json{{"state", st.state()},
                {"leds", st.leds()},
                {"scans", st.scans()},
                {"spooled", st.spooled()},
                {"last_outcome", st.last_outcome()},
                {"last_error", st.last_error()},
                {"config_yaml", st.config_yaml()},
                {"vision", vision}};
  }

  // Follows the booths for one session until the browser goes, the session ends or the
  // console stops: an event at once, then at every change (boothsChanged()), and a comment
  // every kEventKeepAlive so that a browser gone without a word is noticed.
  asio::awaitable<void> streamEvents(Stream& stream, const std::string& token) {
    auto me = std::make_shared<Subscriber>(io);
    subscribers.push_back(me);
    struct Leave {
      Impl& impl;
      std::shared_ptr<Subscriber> me;
      ~Leave() { std::erase(impl.subscribers, me); }
    } leave{*this, me};
    std::string head =
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
        "X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n";
    beast::get_lowest_layer(stream).expires_never();
    co_await asio::async_write(stream, asio::buffer(head), use_awaitable);
    bool changed = true;
    while (!stopping) {
      Session* s = live(token);
      if (!s)
        break;
      s->last = Clock::now();
      me->changed = false;
      std::string out;
      if (changed) {
        const json list = co_await boothsJson(false);
        out = "event: booths\ndata: " + list.dump() + "\n\n";
      } else {
        out = ": still here\n\n";
      }
      beast::get_lowest_layer(stream).expires_after(kReadTimeout);
      co_await asio::async_write(stream, asio::buffer(out), use_awaitable);
      beast::get_lowest_layer(stream).expires_never();
      if (me->changed) {
        changed = true;  // a change came while this was written
        continue;
      }
      me->wake.expires_after(kEventKeepAlive);
      boost::system::error_code ec;
      co_await me->wake.async_wait(asio::redirect_error(use_awaitable, ec));
      changed = me->changed;
    }
  }

  // Every booth online or known from its scans, with what it last pushed of its status;
  // `ask`: online booths that pushed none are asked (3 s at most each).
  asio::awaitable<json> boothsJson(bool ask) {
    const auto online = booths.online();
    const auto known = co_await offload([&] { return store.boothIds(); });
    std::set<std::string> ids(known.begin(), known.end());
    ids.insert(online.begin(), online.end());
    json list = json::array();
    for (const std::string& id : ids) {
      json b{{"booth_id", id},
             {"online", std::find(online.begin(), online.end(), id) != online.end()}};
      if (b["online"]) {
        std::optional<v1::Status> st = booths.status(id);
        if (!st && ask) {
          v1::BoothRequest req;
          req.set_booth_id(id);
          req.mutable_request()->mutable_status();
          const v1::ControlReply r =
              co_await booths.request(std::move(req), std::chrono::seconds(3));
          if (r.ok() && r.reply().has_status())
            st = r.reply().status();
          else
            b["last_error"] = r.message();
        }
        if (st) {
          json fields = statusJson(*st);
          fields.erase("config_yaml");
          fields.erase("vision");
          b.update(fields);
        }
      }
      list.push_back(std::move(b));
    }
    co_return list;
  }

  void broadcast() {
    for (const auto& s : subscribers) {
      s->changed = true;
      s->wake.cancel();
    }
  }

  asio::awaitable<Response> listBooths() {
    json list = co_await boothsJson(true);
    co_return jsonResponse(http::status::ok, json{{"booths", std::move(list)}});
  }

  asio::awaitable<Response> boothStatus(const std::string& id) {
    const auto online = booths.online();
    if (std::find(online.begin(), online.end(), id) == online.end())
      co_return error(http::status::not_found, "booth " + id + " is not connected");
    v1::BoothRequest req;
    req.set_booth_id(id);
    req.mutable_request()->mutable_status();
    const v1::ControlReply r = co_await booths.request(std::move(req), std::chrono::seconds(5));
    if (!r.ok() || !r.reply().has_status())
      co_return error(http::status::bad_gateway, "booth " + id + ": " + r.message());
    json out = statusJson(r.reply().status());
    out["booth_id"] = id;
    out["online"] = true;
    try {
      out["config"] = yamlToJson(YAML::Load(r.reply().status().config_yaml()));
    } catch (const YAML::Exception&) {
      out["config"] = nullptr;
    }
    co_return jsonResponse(http::status::ok, out);
  }

  asio::awaitable<Response> listScans(const std::map<std::string, std::string>& query) {
    server::ScanQuery q;
    auto number = [&](const char* key, int& out, int lo, int hi) -> bool {
      const auto it = query.find(key);
      if (it == query.end())
        return true;
      try {
        size_t used = 0;
        const int v = std::stoi(it->second, &used);
        if (used != it->second.size() || v < lo || v > hi)
          return false;
        out = v;
        return true;
      } catch (const std::exception&) {
        return false;
      }
    };
    if (!number("limit", q.limit, 1, kMaxPageSize))
      co_return error(http::status::bad_request,
                      "limit must be a whole number 1 … " + std::to_string(kMaxPageSize));
    if (!number("offset", q.offset, 0, std::numeric_limits<int>::max()))
      co_return error(http::status::bad_request, "offset must be a whole number ≥ 0");
    if (auto it = query.find("booth"); it != query.end())
      q.booth_id = it->second;
    if (auto it = query.find("status"); it != query.end())
      q.status = it->second;
    const server::ScanPage page = co_await offload([&] { return store.query(q); });
    json scans = json::array();
    for (const auto& r : page.scans) {
      scans.push_back(record(r));
    }
    co_return jsonResponse(
        http::status::ok,
        json{{"scans", scans}, {"total", page.total}, {"limit", q.limit}, {"offset", q.offset}});
  }

  asio::awaitable<Response> scanDetail(const std::string& id) {
    const auto found = co_await offload([&] {
      std::optional<json> out;
      const auto r = store.find(id);
      if (!r)
        return out;
      const fs::path dir = store.dirOf(id);
      json files = json::array();
      std::error_code ec;
      for (auto it = fs::recursive_directory_iterator(dir, ec);
           !ec && it != fs::recursive_directory_iterator() && files.size() < 1000;
           it.increment(ec)) {
        if (it->is_regular_file(ec))
          files.push_back(
              json{{"name", fs::relative(it->path(), dir).string()}, {"bytes", it->file_size(ec)}});
      }
      out = record(*r);
      (*out)["manifest"] = readJsonFile(dir / "manifest.json");
      (*out)["measurements"] = readJsonFile(dir / "measurements.json");
      (*out)["files"] = std::move(files);
      return out;
    });
    if (!found)
      co_return error(http::status::not_found, "no scan " + id + " in the store");
    co_return jsonResponse(http::status::ok, *found);
  }

  asio::awaitable<Response> scanFile(const std::string& id, std::vector<std::string> names,
                                     bool download) {
    const auto file = co_await offload([&]() -> std::optional<fs::path> {
      if (!store.find(id))
        return std::nullopt;
      return fileUnder(store.dirOf(id), names);
    });
    std::string shown;
    for (const auto& n : names)
      shown += (shown.empty() ? "" : "/") + n;
    if (!file)
      co_return error(http::status::not_found, "scan " + id + " has no file " + shown);
    co_return sendFile(*file, download);
  }

  asio::awaitable<Response> eraseScan(const std::string& id, const std::string& user) {
    const auto outcome = co_await offload([&]() -> std::pair<bool, std::string> {
      if (!store.find(id))
        return {false, "no scan " + id + " in the store"};
      try {
        return {true, store.erase(id)};
      } catch (const server::StoreError& e) {
        return {false, e.what()};
      }
    });
    if (!outcome.first)
      co_return error(outcome.second.rfind("no scan", 0) == 0 ? http::status::not_found
                                                              : http::status::conflict,
                      outcome.second);
    BB_LOG(web, Warning) << "user " << user << " erased scan " << id << ": " << outcome.second;
    co_return jsonResponse(http::status::ok, json{{"scan_id", id}, {"erased", outcome.second}});
  }

  asio::io_context& io;
  WebConfig config;
  server::ScanStore& store;
  Booths& booths;
  asio::ssl::context tls_context;
  asio::ip::tcp::acceptor acceptor;
  asio::thread_pool work{2};
  fs::path users_file, assets;
  std::map<std::string, User> users;
  const std::string decoy_hash = hashPassword("no such user");  // checked for unknown names
  int64_t users_stamp = -2;  // the users file's mtime and size when read (-1: absent)
  std::map<std::string, Session> sessions;  // by token
  Throttle throttle;
  int connections = 0;
  std::map<std::string, int> per_address;
  struct Subscriber {
    explicit Subscriber(asio::io_context& io_context) : wake(io_context) {}
    asio::steady_timer wake;
    bool changed = false;
  };
  std::vector<std::shared_ptr<Subscriber>> subscribers;  // event streams open now
  bool stopping = false;
};

Console::Console(asio::io_context& io, const WebConfig& config, const link::TlsFiles& tls,
                 server::ScanStore& store, Booths& booths)
    : impl_(std::make_shared<Impl>(io, config, tls, store, booths)) {}

Console::~Console() {
  boost::system::error_code ignored;
  impl_->acceptor.close(ignored);
  impl_->stopping = true;
  impl_->broadcast();
  impl_->work.join();
}

void Console::start() {
  asio::co_spawn(impl_->io, impl_->accept(), asio::detached);
  BB_LOG(web, Info) << "console on https://" << impl_->config.listen_address << ":" << port()
                    << "/, users in " << impl_->users_file.string();
}

void Console::boothsChanged() {
  impl_->broadcast();
}

uint16_t Console::port() const {
  return impl_->acceptor.local_endpoint().port();
}

}  // namespace bodybooth::web
