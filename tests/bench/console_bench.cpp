// The console's scans list over a store of 10 000 scans: a page of 25 as the store answers it
// (the SQL count and page), and as a browser gets it over HTTPS on loopback (keep-alive: the
// request parsed, the session checked, the index queried on the console's worker threads,
// the JSON written). Each beside a floor from the same run: the index's COUNT(*) alone, and
// the smallest authenticated call (GET /api/v1/session) on the same connection. Run:
//   build/bench/tests/bench/console_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "host/web/console.hpp"
#include "host/web/password.hpp"
#include "host/web/users.hpp"

namespace {
namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace http = beast::http;
namespace asio = boost::asio;
using namespace bodybooth;
using namespace std::chrono_literals;

constexpr int kScans = 10000;

class NoBooths : public web::Booths {
 public:
  std::vector<std::string> online() override { return {}; }
  std::optional<wire::v1::Status> status(const std::string&) override { return std::nullopt; }
  asio::awaitable<wire::v1::ControlReply> request(wire::v1::BoothRequest,
                                                  std::chrono::seconds) override {
    co_return wire::v1::ControlReply{};
  }
};

// 10 000 scans from four booths over a year, indexed as the store indexes them (the rows
// written in one transaction: put() would fsync each package).
void fillIndex(const fs::path& root) {
  { server::ScanStore schema(root); }
  sqlite3* db = nullptr;
  sqlite3_open((root / "index.sqlite").c_str(), &db);
  sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
  sqlite3_stmt* ins = nullptr;
  sqlite3_prepare_v2(db,
                     "INSERT INTO scans (scan_id, booth_id, status, error, received_unix_ms, "
                     "bytes) VALUES (?, ?, ?, ?, ?, ?)",
                     -1, &ins, nullptr);
  const char* statuses[] = {"done", "done", "done", "failed", "received"};
  for (int i = 0; i < kScans; ++i) {
    char id[40];
    std::snprintf(id, sizeof id, "%08x-0000-4000-8000-%012x", i, i * 7919);
    const std::string booth = "booth-" + std::to_string(1 + i % 4);
    const char* status = statuses[i % 5];
    sqlite3_bind_text(ins, 1, id, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 2, booth.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 3, status, -1, SQLITE_STATIC);
    sqlite3_bind_text(ins, 4, i % 5 == 3 ? "front view: no subject found" : "", -1, SQLITE_STATIC);
    sqlite3_bind_int64(ins, 5, 1766000000000LL + int64_t{i} * 3153600);
    sqlite3_bind_int64(ins, 6, 4000000 + i);
    sqlite3_step(ins);
    sqlite3_reset(ins);
  }
  sqlite3_finalize(ins);
  sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(db);
}

struct Fixture {
  fs::path root =
      fs::temp_directory_path() / ("bodybooth-console-bench-" + std::to_string(::getpid()));
  std::unique_ptr<server::ScanStore> store;
  NoBooths booths;
  asio::io_context io;
  std::unique_ptr<web::Console> console;
  std::thread thread;
  // The browser's side: one keep-alive connection, logged in.
  asio::io_context client_io;
  asio::ssl::context client_tls{asio::ssl::context::tls_client};
  std::unique_ptr<beast::ssl_stream<beast::tcp_stream>> stream;
  beast::flat_buffer buffer;
  std::string cookie, host;

  Fixture() {
    fs::remove_all(root);
    fs::create_directories(root);
    const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
    for (const std::string& cmd : {certs + "ca " + (root / "pki").string(),
                                   certs + "host " + (root / "pki").string() + " host-1"}) {
      if (std::system((cmd + " > /dev/null").c_str()) != 0)
        throw std::runtime_error(cmd + " failed");
    }
    fillIndex(root / "store");
    store = std::make_unique<server::ScanStore>(root / "store");
    web::addUser(root / "store/users", "viewer-1", web::Role::Viewer, "bench password");
    web::WebConfig c;
    c.enabled = true;
    c.port = 0;
    c.assets = root;
    console = std::make_unique<web::Console>(
        io, c,
        link::TlsFiles{root / "pki/ca.crt", root / "pki/host-1.crt", root / "pki/host-1.key", {}},
        *store, booths);
    console->start();
    thread = std::thread([this] { io.run(); });
    host = "127.0.0.1:" + std::to_string(console->port());
    stream = std::make_unique<beast::ssl_stream<beast::tcp_stream>>(client_io, client_tls);
    beast::get_lowest_layer(*stream).connect(
        asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), console->port()));
    stream->handshake(asio::ssl::stream_base::client);
    auto r = call(http::verb::post, "/api/v1/session",
                  R"({"user": "viewer-1", "password": "bench password"})");
    const std::string set = std::string(r[http::field::set_cookie]);
    cookie = set.substr(0, set.find(';'));
  }
  ~Fixture() {
    io.stop();
    thread.join();
    console.reset();
    store.reset();
    fs::remove_all(root);
  }

  http::response<http::string_body> call(http::verb m, const std::string& target,
                                         const std::string& body = "") {
    http::request<http::string_body> req(m, target, 11);
    req.set(http::field::host, host);
    req.keep_alive(true);
    if (!cookie.empty())
      req.set(http::field::cookie, cookie);
    if (!body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = body;
    }
    req.prepare_payload();
    http::write(*stream, req);
    http::response<http::string_body> res;
    http::read(*stream, buffer, res);
    if (res.result() != http::status::ok)
      throw std::runtime_error(target + ": HTTP " + std::to_string(res.result_int()));
    return res;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// Floor: the index's count of every scan, the first half of any page's work.
void BM_IndexCountFloor(benchmark::State& state) {
  server::ScanQuery q;
  q.limit = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(fixture().store->query(q).total);
}
BENCHMARK(BM_IndexCountFloor)->Unit(benchmark::kMillisecond);

// The server's time for a page: the count and 25 rows, newest first, at the start, deep in,
// and with both filters.
void BM_StorePage(benchmark::State& state) {
  server::ScanQuery q;
  q.limit = 25;
  q.offset = static_cast<int>(state.range(0));
  if (state.range(1)) {
    q.booth_id = "booth-3";
    q.status = "done";
  }
  size_t rows = 0;
  for (auto _ : state)
    rows = fixture().store->query(q).scans.size();
  if (rows != 25)
    state.SkipWithError("a page of 25 was expected");
}
BENCHMARK(BM_StorePage)
    ->Args({0, 0})
    ->Args({kScans - 25, 0})
    ->Args({1000, 1})
    ->ArgNames({"offset", "filtered"})
    ->Unit(benchmark::kMillisecond);

// Floor over HTTPS: the smallest authenticated call on the same connection.
void BM_HttpsSessionFloor(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(fixture().call(http::verb::get, "/api/v1/session").body().size());
}
BENCHMARK(BM_HttpsSessionFloor)->Unit(benchmark::kMillisecond);

void BM_HttpsScansPage(benchmark::State& state) {
  const std::string target = "/api/v1/scans?limit=25&offset=" + std::to_string(state.range(0)) +
                             (state.range(1) ? "&booth=booth-3&status=done" : "");
  size_t bytes = 0;
  for (auto _ : state)
    bytes = fixture().call(http::verb::get, target).body().size();
  state.counters["json_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_HttpsScansPage)
    ->Args({0, 0})
    ->Args({kScans - 25, 0})
    ->Args({1000, 1})
    ->ArgNames({"offset", "filtered"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
