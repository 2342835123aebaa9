// The host's scan store: root/scans/<scan_id>/ holds each scan package as it arrived (and,
// once reconstructed, its model, measurements and previews); root/index.sqlite indexes them
// with the booth they came from and their status. Thread-safe.
//
// An erased scan leaves only its id and when (the `erased` table), so that a booth sending
// it again is told so and it is not stored anew.
//
// A package is written under root/.incoming/, every file and directory fsynced, then renamed
// into scans/ and indexed: put() returns only when the scan survives a crash, which is when
// the server acknowledges it. A scan id already in the store is not written again
// (redelivery after a lost acknowledgement), so each scan is stored exactly once.
#pragma once

#include <sqlite3.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/wire/frame.hpp"

namespace bodybooth::server {

// received → reconstructing → done | failed | retrying → reconstructing → …
// "retrying": the last attempt met a fault of the host's (its storage, its memory), not of
// the scan's; it is tried again at retry_unix_ms, also after a restart.
struct ScanRecord {
  std::string scan_id;
  std::string booth_id;
  std::string status;
  std::string error;  // failed: "<step>: <reason>"; retrying: the last attempt's fault
  int64_t received_unix_ms = 0;
  int64_t bytes = 0;
  int attempts = 0;  // reconstructions started
  int64_t retry_unix_ms = 0;
  std::string flags;  // the reconstruction's provenance flags, "; "-separated
};

// One page of the index, newest first: scans matching every filter that is set.
struct ScanQuery {
  std::string booth_id;  // "" = any booth
  std::string status;    // "" = any status
  int limit = 50;
  int offset = 0;
};
struct ScanPage {
  std::vector<ScanRecord> scans;
  int64_t total = 0;  // how many match, over all pages
};

enum class PutResult { Stored, AlreadyStored, Erased };  // Erased: erased here, not again

// What a scan store keeps, and for how long (host.yaml `retention`; 0 days = kept).
struct Retention {
  bool raw_after_model = false;  // the booth's camera frames (raw/) removed once it is done
  int raw_days = 0;              // … or this long after it was received
  int colour_days = 0;           // the views' colour and overlay photographs
  int scan_days = 0;             // the whole scan, erased
  bool any() const { return raw_after_model || raw_days > 0 || colour_days > 0 || scan_days > 0; }
  bool operator==(const Retention&) const = default;
};

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ScanStore {
 public:
  // Opens (or creates) the store and recovers from a crash: half-written packages are
  // removed, scans renamed into place but not yet indexed are indexed, and scans left
  // "reconstructing" go back to "received". An index from an earlier version gains the
  // columns added since.
  explicit ScanStore(std::filesystem::path root);
  ~ScanStore();
  ScanStore(const ScanStore&) = delete;
  ScanStore& operator=(const ScanStore&) = delete;

  // `package` must have passed wire::checkPackage. Throws StoreError (disk full, …).
  PutResult put(const wire::v1::ScanPackage& package, const std::string& booth_id);

  std::optional<ScanRecord> find(const std::string& scan_id) const;
  std::vector<ScanRecord> list() const;  // oldest first
  ScanPage query(const ScanQuery& q) const;
  std::vector<std::string> boothIds() const;  // every booth with a scan in the index, sorted
  // The oldest scan that is "received" or "retrying" and due, now marked "reconstructing";
  // nothing when there is none.
  std::optional<ScanRecord> claimNext();
  void finish(const std::string& scan_id, bool ok, const std::string& error,
              const std::string& flags = "");
  // The attempt met a transient fault: "retrying", due again `delay` from now.
  void retryLater(const std::string& scan_id, const std::string& error,
                  std::chrono::milliseconds delay);
  // When the earliest "retrying" scan is due (Unix ms); nothing when none is waiting.
  std::optional<int64_t> nextRetryUnixMs() const;

  // Erases a scan: its directory (every file the booth sent and the host derived) and its
  // index entry, leaving a tombstone. Returns what was removed, for the log and the caller.
  // Throws StoreError for an unknown scan or one being reconstructed or written now.
  std::string erase(const std::string& scan_id);
  bool erased(const std::string& scan_id) const;
  // Applies a retention policy as of `now_unix_ms`; one line per thing removed.
  std::vector<std::string> sweep(const Retention& policy, int64_t now_unix_ms);

  std::filesystem::path dirOf(const std::string& scan_id) const;
  const std::filesystem::path& root() const { return root_; }

 private:
  void exec(const char* sql) const;
  void insert(const std::string& scan_id, const std::string& booth_id, int64_t bytes);
  void migrate();
  void recover();

  std::filesystem::path root_;
  sqlite3* db_ = nullptr;
  mutable std::mutex db_mutex_;
  std::mutex claims_mutex_;
  std::condition_variable claims_changed_;
  std::set<std::string> writing_;  // scan ids being written by put()
};

}  // namespace bodybooth::server
