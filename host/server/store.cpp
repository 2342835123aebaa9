#include "host/server/store.hpp"

#include <chrono>
#include <cstdio>
#include <random>

#include "common/log/log.hpp"
#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::server {
namespace fs = std::filesystem;
namespace {

int64_t nowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A prepared statement, finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw StoreError(std::string("scan index: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW)
      return true;
    if (rc != SQLITE_DONE)
      throw StoreError(std::string("scan index: ") + sqlite3_errmsg(db_));
    return false;
  }
  std::string text(int col) const {
    const auto* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  sqlite3_stmt* raw() const { return stmt_; }
  ScanRecord record() const {
    ScanRecord r;
    r.scan_id = text(0);
    r.booth_id = text(1);
    r.status = text(2);
    r.error = text(3);
    r.received_unix_ms = integer(4);
    r.bytes = integer(5);
    r.attempts = static_cast<int>(integer(6));
    r.retry_unix_ms = integer(7);
    r.flags = text(8);
    return r;
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kColumns =
    "scan_id, booth_id, status, error, received_unix_ms, bytes, attempts, retry_unix_ms, flags";

}  // namespace

ScanStore::ScanStore(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_ / "scans", ec);
  fs::create_directories(root_ / ".incoming", ec);
  if (ec)
    throw StoreError("scan store " + root_.string() + ": cannot create it: " + ec.message());
  const fs::path index = root_ / "index.sqlite";
  if (sqlite3_open_v2(index.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw StoreError(index.string() + ": cannot open the scan index: " + why);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec(
      "CREATE TABLE IF NOT EXISTS scans ("
      " scan_id TEXT PRIMARY KEY, booth_id TEXT NOT NULL, status TEXT NOT NULL,"
      " error TEXT NOT NULL DEFAULT '', received_unix_ms INTEGER NOT NULL,"
      " bytes INTEGER NOT NULL, finished_unix_ms INTEGER,"
      " attempts INTEGER NOT NULL DEFAULT 0, retry_unix_ms INTEGER NOT NULL DEFAULT 0,"
      " flags TEXT NOT NULL DEFAULT '')");
  exec(
      "CREATE TABLE IF NOT EXISTS erased ("
      " scan_id TEXT PRIMARY KEY, booth_id TEXT NOT NULL, erased_unix_ms INTEGER NOT NULL)");
  migrate();
  exec("CREATE INDEX IF NOT EXISTS scans_by_time ON scans (received_unix_ms, scan_id)");
  exec("CREATE INDEX IF NOT EXISTS scans_by_booth ON scans (booth_id, received_unix_ms)");
  recover();
}

ScanStore::~ScanStore() {
  sqlite3_close(db_);
}

void ScanStore::exec(const char* sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string why = message ? message : "unknown error";
    sqlite3_free(message);
    throw StoreError((root_ / "index.sqlite").string() + ": " + why);
  }
}

void ScanStore::migrate() {
  std::set<std::string> columns;
  {
    std::lock_guard lock(db_mutex_);
    Statement q(db_, "SELECT name FROM pragma_table_info('scans')");
    while (q.step()) {
      columns.insert(q.text(0));
    }
  }
  if (!columns.contains("attempts"))
    exec("ALTER TABLE scans ADD COLUMN attempts INTEGER NOT NULL DEFAULT 0");
  if (!columns.contains("retry_unix_ms"))
    exec("ALTER TABLE scans ADD COLUMN retry_unix_ms INTEGER NOT NULL DEFAULT 0");
  if (!columns.contains("flags"))
    exec("ALTER TABLE scans ADD COLUMN flags TEXT NOT NULL DEFAULT ''");
}

void ScanStore::recover() {
  for (const auto& e : fs::directory_iterator(root_ / ".incoming")) {
    fs::remove_all(e.path());
  }
  std::lock_guard lock(db_mutex_);
  for (const auto& e : fs::directory_iterator(root_ / "scans")) {
    const std::string id = e.path().filename().string();
    if (!e.is_directory() || !scan::isUuid(id))
      continue;
    Statement q(db_, "SELECT 1 FROM scans WHERE scan_id = ?");
    if (q.bind(1, id).step())
      continue;
    Statement gone(db_, "SELECT 1 FROM erased WHERE scan_id = ?");
    if (gone.bind(1, id).step()) {  // erased, and the host stopped before the files went
      fs::remove_all(e.path());
      BB_LOG(store, Warning) << "scan " << id << " was erased: its files are removed now";
      continue;
    }
    int64_t bytes = 0;
    for (const auto& f : fs::recursive_directory_iterator(e.path())) {
      if (f.is_regular_file())
        bytes += static_cast<int64_t>(f.file_size());
    }
    Statement ins(db_,
                  "INSERT INTO scans (scan_id, booth_id, status, received_unix_ms, bytes)"
                  " VALUES (?, '', 'received', ?, ?)");
    ins.bind(1, id).bind(2, nowUnixMs()).bind(3, bytes).step();
    BB_LOG(store, Warning) << "scan " << id << " was stored but not indexed: indexed now";
  }
  exec("UPDATE scans SET status = 'received' WHERE status = 'reconstructing'");
}

fs::path ScanStore::dirOf(const std::string& scan_id) const {
  return root_ / "scans" / scan_id;
}

void ScanStore::insert(const std::string& scan_id, const std::string& booth_id, int64_t bytes) {
  std::lock_guard lock(db_mutex_);
  Statement ins(db_,
                "INSERT OR IGNORE INTO scans (scan_id, booth_id, status, received_unix_ms, bytes)"
                " VALUES (?, ?, 'received', ?, ?)");
  ins.bind(1, scan_id).bind(2, booth_id).bind(3, nowUnixMs()).bind(4, bytes).step();
}

PutResult ScanStore::put(const wire::v1::ScanPackage& package, const std::string& booth_id) {
  const std::string& id = package.scan_id();
  // Two deliveries of one scan (a booth that reconnected while its first upload was still
  // being written) take turns; the second finds the first's scan.
  std::unique_lock claim(claims_mutex_);
  claims_changed_.wait(claim, [&] { return !writing_.contains(id); });
  const fs::path final_dir = dirOf(id);
  int64_t bytes = 0;
  for (const auto& f : package.files()) {
    bytes += static_cast<int64_t>(f.data().size());
  }
  if (erased(id))
    return PutResult::Erased;
  if (fs::exists(final_dir)) {
    claim.unlock();
    insert(id, booth_id, bytes);  // a crash between rename and index
    return PutResult::AlreadyStored;
  }
  writing_.insert(id);
  claim.unlock();
  struct Release {
    ScanStore& s;
    const std::string& id;
    ~Release() {
      std::lock_guard l(s.claims_mutex_);
      s.writing_.erase(id);
      s.claims_changed_.notify_all();
    }
  } release{*this, id};

  std::random_device rd;
  const fs::path work = root_ / ".incoming" / (id + "-" + std::to_string(rd()));
  try {
    wire::writePackage(package, work);
    fs::rename(work, final_dir);
    scan::syncDirectory(root_ / "scans");
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove_all(work, ignored);
    throw StoreError("scan " + id + ": cannot store it: " + e.what());
  }
  insert(id, booth_id, bytes);
  return PutResult::Stored;
}

std::optional<ScanRecord> ScanStore::find(const std::string& scan_id) const {
  std::lock_guard lock(db_mutex_);
  Statement q(db_, (std::string("SELECT ") + kColumns + " FROM scans WHERE scan_id = ?").c_str());
  if (q.bind(1, scan_id).step())
    return q.record();
  return std::nullopt;
}

std::vector<ScanRecord> ScanStore::list() const {
  std::lock_guard lock(db_mutex_);
  Statement q(db_,
              (std::string("SELECT ") + kColumns + " FROM scans ORDER BY received_unix_ms, scan_id")
                  .c_str());
  std::vector<ScanRecord> out;
  while (q.step()) {
    out.push_back(q.record());
  }
  return out;
}

ScanPage ScanStore::query(const ScanQuery& q) const {
  // Each filter is either off (its parameter "") or an equality: one statement for all four
  // combinations, and the received_unix_ms index serves the order.
  constexpr const char* kWhere = " WHERE (?1 = '' OR booth_id = ?1) AND (?2 = '' OR status = ?2)";
  std::lock_guard lock(db_mutex_);
  ScanPage page;
  Statement count(db_, (std::string("SELECT COUNT(*) FROM scans") + kWhere).c_str());
  count.bind(1, q.booth_id).bind(2, q.status);
  if (count.step())
    page.total = count.integer(0);
  Statement rows(db_, (std::string("SELECT ") + kColumns + " FROM scans" + kWhere +
                       " ORDER BY received_unix_ms DESC, scan_id DESC LIMIT ?3 OFFSET ?4")
                          .c_str());
  rows.bind(1, q.booth_id).bind(2, q.status).bind(3, int64_t{q.limit}).bind(4, int64_t{q.offset});
  while (rows.step()) {
    page.scans.push_back(rows.record());
  }
  return page;
}

std::vector<std::string> ScanStore::boothIds() const {
  std::lock_guard lock(db_mutex_);
  Statement q(db_, "SELECT DISTINCT booth_id FROM scans ORDER BY booth_id");
  std::vector<std::string> out;
  while (q.step()) {
    out.push_back(q.text(0));
  }
  return out;
}

std::optional<ScanRecord> ScanStore::claimNext() {
  std::lock_guard lock(db_mutex_);
  Statement q(db_, (std::string("UPDATE scans SET status = 'reconstructing',"
                                " attempts = attempts + 1 WHERE scan_id = ("
                                " SELECT scan_id FROM scans WHERE status = 'received'"
                                " OR (status = 'retrying' AND retry_unix_ms <= ?)"
                                " ORDER BY received_unix_ms, scan_id LIMIT 1) RETURNING ") +
                    kColumns)
                       .c_str());
  q.bind(1, nowUnixMs());
  std::optional<ScanRecord> r;
  if (q.step())
    r = q.record();
  while (q.step()) {
  }
  return r;
}

void ScanStore::finish(const std::string& scan_id, bool ok, const std::string& error,
                       const std::string& flags) {
  std::lock_guard lock(db_mutex_);
  Statement q(db_,
              "UPDATE scans SET status = ?, error = ?, flags = ?, finished_unix_ms = ?"
              " WHERE scan_id = ?");
  q.bind(1, std::string(ok ? "done" : "failed"))
      .bind(2, error)
      .bind(3, flags)
      .bind(4, nowUnixMs())
      .bind(5, scan_id);
  q.step();
}

void ScanStore::retryLater(const std::string& scan_id, const std::string& error,
                           std::chrono::milliseconds delay) {
  std::lock_guard lock(db_mutex_);
  Statement q(
      db_, "UPDATE scans SET status = 'retrying', error = ?, retry_unix_ms = ? WHERE scan_id = ?");
  q.bind(1, error).bind(2, nowUnixMs() + delay.count()).bind(3, scan_id);
  q.step();
}

std::optional<int64_t> ScanStore::nextRetryUnixMs() const {
  std::lock_guard lock(db_mutex_);
  Statement q(db_, "SELECT MIN(retry_unix_ms) FROM scans WHERE status = 'retrying'");
  if (q.step() && sqlite3_column_type(q.raw(), 0) != SQLITE_NULL)
    return q.integer(0);
  return std::nullopt;
}

bool ScanStore::erased(const std::string& scan_id) const {
  std::lock_guard lock(db_mutex_);
  Statement q(db_, "SELECT 1 FROM erased WHERE scan_id = ?");
  return q.bind(1, scan_id).step();
}

std::string ScanStore::erase(const std::string& scan_id) {
  std::unique_lock claim(claims_mutex_);
  if (writing_.contains(scan_id))
    throw StoreError("scan " + scan_id + " is being stored; erase it in a moment");
  const std::optional<ScanRecord> r = find(scan_id);
  if (!r)
    throw StoreError(erased(scan_id) ? "scan " + scan_id + " is already erased"
                                     : "no scan " + scan_id + " in the store");
  if (r->status == "reconstructing")
    throw StoreError("scan " + scan_id + " is being reconstructed; erase it once it is done");
  // The tombstone first: a host stopped before the files are gone removes them at its start.
  {
    std::lock_guard lock(db_mutex_);
    exec("BEGIN IMMEDIATE");
    try {
      Statement ins(db_,
                    "INSERT OR REPLACE INTO erased (scan_id, booth_id, erased_unix_ms)"
                    " VALUES (?, ?, ?)");
      ins.bind(1, scan_id).bind(2, r->booth_id).bind(3, nowUnixMs()).step();
      // Not if a worker claimed it since the look above.
      Statement del(db_, "DELETE FROM scans WHERE scan_id = ? AND status != 'reconstructing'");
      del.bind(1, scan_id).step();
      if (sqlite3_changes(db_) != 1)
        throw StoreError("scan " + scan_id + " is being reconstructed; erase it once it is done");
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  const fs::path dir = dirOf(scan_id);
  size_t files = 0;
  uintmax_t bytes = 0;
  std::error_code ec;
  for (const auto& f : fs::recursive_directory_iterator(dir, ec)) {
    if (f.is_regular_file()) {
      ++files;
      bytes += f.file_size();
    }
  }
  fs::remove_all(dir, ec);
  if (ec)
    throw StoreError("scan " + scan_id + ": its index entry is erased but not all of " +
                     dir.string() + " (" + ec.message() + "); the next start removes the rest");
  scan::syncDirectory(root_ / "scans");
  char text[256];
  std::snprintf(text, sizeof text,
                "erased scan %s (booth %s): %zu files, %.1f MB in %s, and its "
                "index entry",
                scan_id.c_str(), r->booth_id.c_str(), files, static_cast<double>(bytes) / 1e6,
                dir.c_str());
  BB_LOG(store, Info) << text;
  return text;
}

std::vector<std::string> ScanStore::sweep(const Retention& policy, int64_t now_unix_ms) {
  std::vector<std::string> removed;
  if (!policy.any())
    return removed;
  constexpr int64_t kDayMs = 24LL * 3600 * 1000;
  auto older = [&](const ScanRecord& r, int days) {
    return days > 0 && now_unix_ms - r.received_unix_ms >= days * kDayMs;
  };
  for (const ScanRecord& r : list()) {
    if (r.status == "reconstructing" || r.status == "received" || r.status == "retrying")
      continue;  // still to be made: its inputs are needed
    const fs::path dir = dirOf(r.scan_id);
    if (older(r, policy.scan_days)) {
      removed.push_back(erase(r.scan_id) + " (older than " + std::to_string(policy.scan_days) +
                        " days)");
      continue;
    }
    std::error_code ec;
    if (fs::exists(dir / "raw", ec) &&
        ((policy.raw_after_model && r.status == "done") || older(r, policy.raw_days))) {
      fs::remove_all(dir / "raw", ec);
      if (!ec)
        removed.push_back("scan " + r.scan_id + ": raw captures removed");
    }
    if (older(r, policy.colour_days)) {
      scan::Manifest m;
      try {
        m = scan::readManifest(dir);
      } catch (const std::exception& e) {
        BB_LOG(store, Warning) << "retention: scan " << r.scan_id
                               << ": its colour images cannot be found: " << e.what();
        continue;
      }
      int n = 0;
      for (auto& [view, v] : m.views) {
        for (std::string* file : {&v.colour, &v.overlay}) {
          if (!file->empty()) {
            fs::remove(dir / *file, ec);
            file->clear();
            ++n;
          }
        }
      }
      if (n > 0) {
        scan::writeManifest(dir, m);  // says they are gone
        removed.push_back("scan " + r.scan_id + ": " + std::to_string(n) +
                          " colour and overlay images removed");
      }
    }
  }
  for (const std::string& line : removed) {
    BB_LOG(store, Info) << "retention: " << line;
  }
  return removed;
}

}  // namespace bodybooth::server
