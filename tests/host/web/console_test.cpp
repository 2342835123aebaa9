// The operator's console over real HTTPS on loopback: sessions, roles, CSRF, the login
// throttle, the scan index's pages and files, erasure, and calls relayed to a booth (a fake
// one, answering as bodyboothd does).
#include "host/web/console.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/wire/package.hpp"
#include "host/web/users.hpp"

namespace bodybooth::web {
namespace {
namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace http = beast::http;
namespace v1 = wire::v1;
using nlohmann::json;
using namespace std::chrono_literals;

// A booth as the server relays to it: booth-1 is online; a parameter whose value is "-1" is
// refused as bodyboothd refuses an out-of-range one.
class FakeBooths : public Booths {
 public:
  std::vector<std::string> online() override { return {"booth-1"}; }
  std::optional<v1::Status> status(const std::string& id) override {
    const auto it = pushed.find(id);
    return it == pushed.end() ? std::nullopt : std::optional(it->second);
  }
  std::map<std::string, v1::Status> pushed;  // what the booths pushed (io thread)
  asio::awaitable<v1::ControlReply> request(v1::BoothRequest request,
                                            std::chrono::seconds) override {
    v1::ControlReply r;
    seen.push_back(request);
    const v1::Request& q = request.request();
    if (q.has_set_parameter() && q.set_parameter().value() == "-1") {
      r.set_message(q.set_parameter().key() + ": -1 is out of range (0 … 100)");
      co_return r;
    }
    if (q.has_preview() && q.preview().value() == "-1") {
      r.set_message(q.preview().key() + ": -1 is out of range (0 … 100)");
      co_return r;
    }
    r.set_ok(true);
    if (q.has_preview()) {
      auto* v = r.mutable_reply()->mutable_preview()->add_views();
      v->set_view("front");
      v->set_overlay_jpeg(std::string("\xff\xd8\xff", 3));
      v = r.mutable_reply()->mutable_preview()->add_views();
      v->set_view("side");
      v->set_error("segmentation: no subject found");
      r.mutable_reply()->mutable_preview()->set_manifest_json("{\"views\": {}}");
    }
    if (q.has_status()) {
      (*r.mutable_reply()->mutable_status()->mutable_vision())["segmentation.chroma_threshold"] =
          8.0;
      r.mutable_reply()->mutable_status()->set_config_yaml("segmentation: {coverage: 0.5}\n");
      r.mutable_reply()->mutable_status()->set_booth_id(request.booth_id());
      r.mutable_reply()->mutable_status()->set_state("idle");
      r.mutable_reply()->mutable_status()->set_scans(7);
    }
    r.set_message(q.has_start_scan() ? "scan 1234 taken" : "done");
    co_return r;
  }
  std::vector<v1::BoothRequest> seen;  // on the io thread; read once it is stopped
};

struct Reply {
  unsigned status = 0;
  http::response<http::string_body> raw;
  json body() const { return json::parse(raw.body(), nullptr, false); }
  std::string header(http::field f) const {
    const auto it = raw.find(f);
    return it == raw.end() ? "" : std::string(it->value());
  }
};

struct Login {
  std::string cookie;  // "bb_session=…"
  std::string csrf;
};

class ConsoleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("bodybooth-console-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
    for (const std::string& cmd : {certs + "ca " + (root_ / "pki").string(),
                                   certs + "host " + (root_ / "pki").string() + " host-1"})
      ASSERT_EQ(std::system((cmd + " > /dev/null").c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_ / "assets");
    std::ofstream(dir_ / "assets/index.html") << "<!doctype html><title>console</title>";
    store_ = std::make_unique<server::ScanStore>(dir_ / "store");
    for (const std::string booth : {"booth-1", "booth-1", "booth-2"})
      scans_.push_back(putScan(booth));
    addUser(dir_ / "store/users", "viewer-1", Role::Viewer, "viewer-1's password");
    addUser(dir_ / "store/users", "operator-1", Role::Operator, "operator-1's password");
    addUser(dir_ / "store/users", "admin-1", Role::Admin, "admin-1's password");
    WebConfig c;
    c.enabled = true;
    c.port = 0;
    c.assets = dir_ / "assets";
    c.session_idle = 60s;
    c.cameras = dir_ / "cameras.json";
    std::ofstream(c.cameras) << R"({"schema": "bodybooth.cameras/1", "cameras": {"front": {
        "rms_px": 0.065, "K": [[988.5, 0, 639.5], [0, 988.5, 479.5], [0, 0, 1]],
        "image_size": [1280, 960], "centre_world": [0, -3.2, 1.3],
        "opencv_check": {"f_px": 976.7, "rms_px": 0.061},
        "residuals_px": [{"id": 0, "name": "A_r0c0", "du": -0.03, "dv": 0.01, "u": 500, "v": 400}]}}})";
    console_ = std::make_unique<Console>(
        io_, c,
        link::TlsFiles{
            root_ / "pki/ca.crt", root_ / "pki/host-1.crt", root_ / "pki/host-1.key", {}},
        *store_, booths_);
    console_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  void TearDown() override {
    io_.stop();
    if (thread_.joinable())
      thread_.join();
    console_.reset();
    store_.reset();
  }

  std::string putScan(const std::string& booth) {
    scan::Manifest m;
    m.scan_id = scan::newScanId();
    m.appliance_id = booth;
    v1::ScanPackage p;
    p.set_scan_id(m.scan_id);
    auto* f = p.add_files();
    f->set_name("manifest.json");
    f->set_data(scan::toJson(m));
    f = p.add_files();
    f->set_name("raw/front.jpg");
    f->set_data("not really a jpeg");
    wire::checkPackage(p);
    store_->put(p, booth);
    std::this_thread::sleep_for(2ms);  // distinct received times: a defined order
    return m.scan_id;
  }

  Reply call(http::verb method, const std::string& target, const std::string& body = "",
             const Login* who = nullptr,
             std::vector<std::pair<std::string, std::string>> headers = {}) {
    asio::io_context io;
    asio::ssl::context ctx(asio::ssl::context::tls_client);
    ctx.load_verify_file((root_ / "pki/ca.crt").string());
    ctx.set_verify_mode(asio::ssl::verify_peer);  // the host's certificate, from the booth CA
    beast::ssl_stream<beast::tcp_stream> s(io, ctx);
    beast::get_lowest_layer(s).expires_after(30s);
    beast::get_lowest_layer(s).connect(
        asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), console_->port()));
    s.handshake(asio::ssl::stream_base::client);
    http::request<http::string_body> req(method, target, 11);
    req.set(http::field::host, "127.0.0.1:" + std::to_string(console_->port()));
    if (!body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = body;
    }
    if (who) {
      req.set(http::field::cookie, who->cookie);
      req.set("X-CSRF-Token", who->csrf);
    }
    for (const auto& [k, v] : headers)
      req.set(k, v);
    req.prepare_payload();
    http::write(s, req);
    beast::flat_buffer buffer;
    Reply r;
    http::read(s, buffer, r.raw);
    r.status = r.raw.result_int();
    return r;
  }

  Login login(const std::string& user, const std::string& password) {
    const Reply r = call(http::verb::post, "/api/v1/session",
                         json{{"user", user}, {"password", password}}.dump());
    EXPECT_EQ(r.status, 200u) << r.raw.body();
    const std::string cookie = r.header(http::field::set_cookie);
    return Login{cookie.substr(0, cookie.find(';')), r.body().value("csrf_token", "")};
  }

  static inline fs::path root_;
  fs::path dir_;
  std::unique_ptr<server::ScanStore> store_;
  std::vector<std::string> scans_;  // oldest first
  FakeBooths booths_;
  asio::io_context io_;
  std::unique_ptr<Console> console_;
  std::thread thread_;
};

TEST_F(ConsoleTest, EveryApiRouteWithoutASessionIsRefused401) {
  const std::string id = scans_[0];
  for (const auto& [m, target] : std::vector<std::pair<http::verb, std::string>>{
           {http::verb::get, "/api/v1/session"},
           {http::verb::delete_, "/api/v1/session"},
           {http::verb::get, "/api/v1/booths"},
           {http::verb::get, "/api/v1/booths/booth-1"},
           {http::verb::get, "/api/v1/events"},
           {http::verb::get, "/api/v1/calibration"},
           {http::verb::get, "/api/v1/calibration/marks/front"},
           {http::verb::post, "/api/v1/booths/booth-1/preview"},
           {http::verb::get, "/api/v1/scans"},
           {http::verb::get, "/api/v1/scans/" + id},
           {http::verb::get, "/api/v1/scans/" + id + "/files/manifest.json"},
           {http::verb::delete_, "/api/v1/scans/" + id},
           {http::verb::post, "/api/v1/booths/booth-1/scan"},
           {http::verb::put, "/api/v1/booths/booth-1/parameters/segmentation.chroma_threshold"},
           {http::verb::get, "/api/v1/no-such-call"}}) {
    const Reply r = call(m, target);
    EXPECT_EQ(r.status, 401u) << target;
    EXPECT_EQ(r.header(http::field::content_type), "application/json") << target;
  }
  Login forged{"bb_session=" + std::string(64, 'a'), "x"};
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &forged).status, 401u);
  EXPECT_TRUE(store_->find(id));
  EXPECT_TRUE(booths_.seen.empty());
}

TEST_F(ConsoleTest, ALoginGivesASecureSessionCookieAndAWrongPasswordDoesNot) {
  const Reply bad = call(http::verb::post, "/api/v1/session",
                         json{{"user", "viewer-1"}, {"password", "guess"}}.dump());
  EXPECT_EQ(bad.status, 401u);
  EXPECT_EQ(bad.header(http::field::set_cookie), "");
  EXPECT_EQ(call(http::verb::post, "/api/v1/session",
                 json{{"user", "nobody"}, {"password", "guess"}}.dump())
                .status,
            401u);
  const Reply ok = call(http::verb::post, "/api/v1/session",
                        json{{"user", "viewer-1"}, {"password", "viewer-1's password"}}.dump());
  ASSERT_EQ(ok.status, 200u) << ok.raw.body();
  const std::string cookie = ok.header(http::field::set_cookie);
  for (const char* attribute : {"bb_session=", "HttpOnly", "Secure", "SameSite=Strict", "Path=/"})
    EXPECT_NE(cookie.find(attribute), std::string::npos) << cookie;
  EXPECT_EQ(ok.body()["user"], "viewer-1");
  EXPECT_EQ(ok.body()["role"], "viewer");
  EXPECT_EQ(ok.body()["csrf_token"].get<std::string>().size(), 64u);
  // A form post (not JSON) cannot log in: a cross-site page cannot log a browser in.
  EXPECT_EQ(call(http::verb::post, "/api/v1/session", "", nullptr,
                 {{"Content-Type", "application/x-www-form-urlencoded"}})
                .status,
            415u);
  const Login viewer{cookie.substr(0, cookie.find(';')), ok.body()["csrf_token"]};
  const Reply me = call(http::verb::get, "/api/v1/session", "", &viewer);
  EXPECT_EQ(me.status, 200u);
  EXPECT_EQ(me.body()["csrf_token"], viewer.csrf);
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/session", "", &viewer).status, 204u);
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &viewer).status, 401u);  // logged out
}

TEST_F(ConsoleTest, EachRoleMayDoWhatItsRoleAllowsAndNoMore) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  const Login op = login("operator-1", "operator-1's password");
  const Login admin = login("admin-1", "admin-1's password");
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &viewer).status, 200u);
  EXPECT_EQ(call(http::verb::post, "/api/v1/booths/booth-1/scan", "", &viewer).status, 403u);
  EXPECT_EQ(call(http::verb::put, "/api/v1/booths/booth-1/parameters/joints.min_arm",
                 json{{"value", "3"}}.dump(), &viewer)
                .status,
            403u);
  const Reply started = call(http::verb::post, "/api/v1/booths/booth-1/scan", "", &op);
  EXPECT_EQ(started.status, 200u) << started.raw.body();
  EXPECT_EQ(started.body()["message"], "scan 1234 taken");
  EXPECT_EQ(call(http::verb::post, "/api/v1/booths/booth-9/scan", "", &op).status, 409u);
  const Reply forbidden = call(http::verb::delete_, "/api/v1/scans/" + scans_[0], "", &op);
  EXPECT_EQ(forbidden.status, 403u);
  EXPECT_NE(forbidden.body()["error"].get<std::string>().find("admin"), std::string::npos);
  EXPECT_TRUE(store_->find(scans_[0]));
  const Reply erased = call(http::verb::delete_, "/api/v1/scans/" + scans_[0], "", &admin);
  EXPECT_EQ(erased.status, 200u) << erased.raw.body();
  EXPECT_FALSE(store_->find(scans_[0]));
  EXPECT_TRUE(store_->erased(scans_[0]));
  EXPECT_FALSE(fs::exists(store_->dirOf(scans_[0])));
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans/" + scans_[0], "", &admin).status, 404u);
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/scans/" + scans_[0], "", &admin).status, 404u);
  io_.stop();
  thread_.join();
  ASSERT_EQ(booths_.seen.size(), 1u);  // the viewer's calls never reached the booth
  EXPECT_TRUE(booths_.seen[0].request().has_start_scan());
}

TEST_F(ConsoleTest, AStateChangeNeedsTheSessionsCsrfTokenAndTheConsolesOrigin) {
  Login admin = login("admin-1", "admin-1's password");
  Login no_token{admin.cookie, ""};
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/scans/" + scans_[1], "", &no_token).status, 403u);
  Login wrong{admin.cookie, std::string(64, '0')};
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/scans/" + scans_[1], "", &wrong).status, 403u);
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/scans/" + scans_[1], "", &admin,
                 {{"Origin", "https://evil.example"}})
                .status,
            403u);
  EXPECT_TRUE(store_->find(scans_[1]));
  EXPECT_EQ(call(http::verb::post, "/api/v1/session",
                 json{{"user", "admin-1"}, {"password", "admin-1's password"}}.dump(), nullptr,
                 {{"Origin", "https://evil.example"}})
                .status,
            403u);
  // Reading needs no token; the console's own origin is accepted.
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &no_token).status, 200u);
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/scans/" + scans_[1], "", &admin,
                 {{"Origin", "https://127.0.0.1:" + std::to_string(console_->port())}})
                .status,
            200u);
}

TEST_F(ConsoleTest, FailedLoginsAreLockedOutForLongerEachTime) {
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(call(http::verb::post, "/api/v1/session",
                   json{{"user", "operator-1"}, {"password", "guess"}}.dump())
                  .status,
              401u);
  }
  // The sixth failure locks the name and the address out for 1 s: even the right password
  // is refused meanwhile, and told when to come back.
  EXPECT_EQ(call(http::verb::post, "/api/v1/session",
                 json{{"user", "operator-1"}, {"password", "guess"}}.dump())
                .status,
            401u);
  const Reply locked =
      call(http::verb::post, "/api/v1/session",
           json{{"user", "operator-1"}, {"password", "operator-1's password"}}.dump());
  EXPECT_EQ(locked.status, 429u);
  EXPECT_EQ(locked.header(http::field::retry_after), "1");
  std::this_thread::sleep_for(1100ms);
  EXPECT_EQ(call(http::verb::post, "/api/v1/session",
                 json{{"user", "operator-1"}, {"password", "operator-1's password"}}.dump())
                .status,
            200u);
}

TEST_F(ConsoleTest, ScansPageNewestFirstWithFiltersAndATotal) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  Reply r = call(http::verb::get, "/api/v1/scans", "", &viewer);
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.body()["total"], 3);
  ASSERT_EQ(r.body()["scans"].size(), 3u);
  EXPECT_EQ(r.body()["scans"][0]["scan_id"], scans_[2]);
  EXPECT_EQ(r.body()["scans"][0]["status"], "received");
  r = call(http::verb::get, "/api/v1/scans?booth=booth-1&limit=1&offset=1", "", &viewer);
  EXPECT_EQ(r.body()["total"], 2);
  ASSERT_EQ(r.body()["scans"].size(), 1u);
  EXPECT_EQ(r.body()["scans"][0]["scan_id"], scans_[0]);
  r = call(http::verb::get, "/api/v1/scans?status=done", "", &viewer);
  EXPECT_EQ(r.body()["total"], 0);
  for (const char* bad : {"limit=0", "limit=501", "limit=ten", "offset=-1", "limit=5x"}) {
    r = call(http::verb::get, std::string("/api/v1/scans?") + bad, "", &viewer);
    EXPECT_EQ(r.status, 400u) << bad;
    EXPECT_NE(r.body()["error"].get<std::string>().find(std::string(bad).substr(0, 5)),
              std::string::npos)
        << r.raw.body();
  }
  r = call(http::verb::get, "/api/v1/booths", "", &viewer);
  ASSERT_EQ(r.status, 200u) << r.raw.body();
  ASSERT_EQ(r.body()["booths"].size(), 2u);
  EXPECT_EQ(r.body()["booths"][0]["booth_id"], "booth-1");
  EXPECT_EQ(r.body()["booths"][0]["online"], true);
  EXPECT_EQ(r.body()["booths"][0]["state"], "idle");
  EXPECT_EQ(r.body()["booths"][1]["online"], false);  // known from its scans
}

TEST_F(ConsoleTest, AScanShowsItsManifestAndServesItsFilesButNothingOutside) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  const std::string id = scans_[1];
  Reply r = call(http::verb::get, "/api/v1/scans/" + id, "", &viewer);
  ASSERT_EQ(r.status, 200u) << r.raw.body();
  EXPECT_EQ(r.body()["manifest"]["scan_id"], id);
  EXPECT_EQ(r.body()["booth_id"], "booth-1");
  EXPECT_TRUE(r.body()["measurements"].is_null());  // not reconstructed
  std::set<std::string> names;
  const json detail = r.body();
  for (const auto& f : detail["files"])
    names.insert(f["name"]);
  EXPECT_EQ(names, (std::set<std::string>{"manifest.json", "raw/front.jpg"}));
  r = call(http::verb::get, "/api/v1/scans/" + id + "/files/raw/front.jpg", "", &viewer);
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.raw.body(), "not really a jpeg");
  EXPECT_EQ(r.header(http::field::content_type), "image/jpeg");
  r = call(http::verb::get, "/api/v1/scans/" + id + "/files/manifest.json?download=1", "", &viewer);
  EXPECT_NE(r.header(http::field::content_disposition).find("attachment"), std::string::npos);
  fs::create_symlink(dir_ / "store/users", store_->dirOf(id) / "link");
  for (const std::string escape :
       {"../../users", "%2e%2e/%2e%2e/users", "..%2f..%2fusers", "link", "raw", "no-such-file"}) {
    r = call(http::verb::get, "/api/v1/scans/" + id + "/files/" + escape, "", &viewer);
    EXPECT_EQ(r.status, 404u) << escape;
    EXPECT_EQ(r.raw.body().find("scrypt"), std::string::npos) << escape;
  }
}

TEST_F(ConsoleTest, ABoothsRefusalOfAParameterComesBackWithItsReason) {
  const Login op = login("operator-1", "operator-1's password");
  Reply r = call(http::verb::put, "/api/v1/booths/booth-1/parameters/segmentation.chroma_threshold",
                 json{{"value", "-1"}}.dump(), &op);
  EXPECT_EQ(r.status, 422u);
  EXPECT_EQ(r.body()["error"], "segmentation.chroma_threshold: -1 is out of range (0 … 100)");
  r = call(http::verb::put, "/api/v1/booths/booth-1/parameters/segmentation.chroma_threshold",
           json{{"value", "9.5"}}.dump(), &op);
  EXPECT_EQ(r.status, 200u);
  r = call(http::verb::put, "/api/v1/booths/booth-1/parameters/segmentation.chroma_threshold",
           json{{"value", 9.5}}.dump(), &op);
  EXPECT_EQ(r.status, 400u);  // the value is YAML text, as bodyboothd.yaml would hold it
  io_.stop();
  thread_.join();
  ASSERT_EQ(booths_.seen.size(), 2u);
  EXPECT_EQ(booths_.seen[1].request().set_parameter().key(), "segmentation.chroma_threshold");
  EXPECT_EQ(booths_.seen[1].request().set_parameter().value(), "9.5");
}

TEST_F(ConsoleTest, APreviewComesBackAsPicturesAndARefusalWithItsReason) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  const Login op = login("operator-1", "operator-1's password");
  const std::string body = json{{"key", "segmentation.chroma_threshold"}, {"value", "9"}}.dump();
  EXPECT_EQ(call(http::verb::post, "/api/v1/booths/booth-1/preview", body, &viewer).status, 403u);
  Reply r = call(http::verb::post, "/api/v1/booths/booth-1/preview", body, &op);
  ASSERT_EQ(r.status, 200u) << r.raw.body();
  const json p = r.body();
  ASSERT_EQ(p["views"].size(), 2u);
  EXPECT_EQ(p["views"][0]["overlay"], "data:image/jpeg;base64,/9j/");
  EXPECT_EQ(p["views"][1]["error"], "segmentation: no subject found");
  EXPECT_TRUE(p["manifest"].contains("views"));
  r = call(http::verb::post, "/api/v1/booths/booth-1/preview",
           json{{"key", "segmentation.chroma_threshold"}, {"value", "-1"}}.dump(), &op);
  EXPECT_EQ(r.status, 422u);
  EXPECT_EQ(r.body()["error"], "segmentation.chroma_threshold: -1 is out of range (0 … 100)");
  EXPECT_EQ(call(http::verb::post, "/api/v1/booths/booth-9/preview", body, &op).status, 409u);
  r = call(http::verb::get, "/api/v1/booths/booth-1", "", &viewer);
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.body()["vision"]["segmentation.chroma_threshold"], 8.0);
  EXPECT_EQ(r.body()["config"]["segmentation"]["coverage"], 0.5);
  EXPECT_EQ(call(http::verb::get, "/api/v1/booths/booth-9", "", &viewer).status, 404u);
}

TEST_F(ConsoleTest, TheBoothsAreFollowedLiveOverServerSentEventsUntilTheSessionEnds) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  asio::io_context io;
  asio::ssl::context ctx(asio::ssl::context::tls_client);
  ctx.set_verify_mode(asio::ssl::verify_none);
  beast::ssl_stream<beast::tcp_stream> s(io, ctx);
  beast::get_lowest_layer(s).expires_after(30s);
  beast::get_lowest_layer(s).connect(
      asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), console_->port()));
  s.handshake(asio::ssl::stream_base::client);
  const std::string get =
      "GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\nCookie: " + viewer.cookie + "\r\n\r\n";
  asio::write(s, asio::buffer(get));
  std::string in;
  auto next = [&](const std::string& until) {
    const size_t n = asio::read_until(s, asio::dynamic_buffer(in), until);
    std::string got = in.substr(0, n);
    in.erase(0, n);
    return got;
  };
  const std::string head = next("\r\n\r\n");
  EXPECT_NE(head.find("200 OK"), std::string::npos) << head;
  EXPECT_NE(head.find("Content-Type: text/event-stream"), std::string::npos) << head;
  auto event = [&] {
    const std::string e = next("\n\n");
    EXPECT_EQ(e.rfind("event: booths\ndata: ", 0), 0u) << e;
    return json::parse(e.substr(e.find("data: ") + 6));
  };
  json booths = event();
  ASSERT_EQ(booths.size(), 2u);
  EXPECT_EQ(booths[0]["booth_id"], "booth-1");
  EXPECT_FALSE(booths[0].contains("state"));  // nothing pushed yet, and not asked
  asio::post(io_, [this] {
    v1::Status st;
    st.set_state("scanning");
    st.set_leds("busy");
    booths_.pushed["booth-1"] = st;
    console_->boothsChanged();
  });
  booths = event();
  EXPECT_EQ(booths[0]["state"], "scanning");
  EXPECT_EQ(booths[0]["leds"], "busy");
  EXPECT_EQ(call(http::verb::delete_, "/api/v1/session", "", &viewer).status, 204u);
  boost::system::error_code ec;
  asio::read_until(s, asio::dynamic_buffer(in), "\n\n", ec);  // the stream ends with it
  EXPECT_TRUE(ec) << "still streaming after the logout: " << in;
}

TEST_F(ConsoleTest, TheCalibrationShowsEachCamerasResidualsAndItsMarksImage) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  Reply r = call(http::verb::get, "/api/v1/calibration", "", &viewer);
  ASSERT_EQ(r.status, 200u) << r.raw.body();
  const json cal = r.body();
  EXPECT_EQ(cal["cameras"]["front"]["f_px"], 988.5);
  EXPECT_EQ(cal["cameras"]["front"]["residuals_px"][0]["name"], "A_r0c0");
  EXPECT_EQ(cal["cameras"]["front"]["marks_image"], false);
  EXPECT_EQ(call(http::verb::get, "/api/v1/calibration/marks/front", "", &viewer).status, 404u);
  std::ofstream(dir_ / "cameras_front_marks.jpg") << "jpeg";
  r = call(http::verb::get, "/api/v1/calibration/marks/front", "", &viewer);
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.raw.body(), "jpeg");
  EXPECT_EQ(call(http::verb::get, "/api/v1/calibration", "", &viewer)
                .body()["cameras"]["front"]["marks_image"],
            true);
  for (const char* other : {"side", "..%2fusers", "front%2f..%2f..%2fstore%2fusers"})
    EXPECT_EQ(call(http::verb::get, std::string("/api/v1/calibration/marks/") + other, "", &viewer)
                  .status,
              404u)
        << other;
}

TEST_F(ConsoleTest, ARemovedUsersSessionEndsAtItsNextRequest) {
  const Login viewer = login("viewer-1", "viewer-1's password");
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &viewer).status, 200u);
  ASSERT_TRUE(removeUser(dir_ / "store/users", "viewer-1"));
  EXPECT_EQ(call(http::verb::get, "/api/v1/scans", "", &viewer).status, 401u);
}

TEST_F(ConsoleTest, ThePagesAreServedWithAStrictContentPolicy) {
  Reply r = call(http::verb::get, "/");
  EXPECT_EQ(r.status, 200u);
  EXPECT_NE(r.raw.body().find("<title>console</title>"), std::string::npos);
  EXPECT_EQ(r.header(http::field::content_type), "text/html; charset=utf-8");
  EXPECT_NE(r.raw.find("Content-Security-Policy"), r.raw.end());
  EXPECT_NE(r.header(http::field::strict_transport_security), "");
  EXPECT_EQ(call(http::verb::get, "/../store/users").status, 404u);
  EXPECT_EQ(call(http::verb::post, "/").status, 405u);
}

}  // namespace
}  // namespace bodybooth::web
