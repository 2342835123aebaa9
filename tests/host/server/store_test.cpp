// The host's scan store: durable, idempotent puts, the index, claims in order, and recovery
// from each point a crash can interrupt a put.
#include "host/server/store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::server {
namespace {
namespace fs = std::filesystem;

wire::v1::ScanPackage makePackage(const std::string& mask = "mask") {
  scan::Manifest m;
  m.scan_id = scan::newScanId();
  wire::v1::ScanPackage p;
  p.set_scan_id(m.scan_id);
  auto* f = p.add_files();
  f->set_name("manifest.json");
  f->set_data(scan::toJson(m));
  f = p.add_files();
  f->set_name("raw/front.jpg");
  f->set_data(mask);
  wire::checkPackage(p);
  return p;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("bodybooth-store-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(StoreTest, StoresEachScanOnceAndIndexesIt) {
  ScanStore store(root_);
  const auto p = makePackage("abc");
  EXPECT_EQ(store.put(p, "booth-1"), PutResult::Stored);
  EXPECT_EQ(store.put(p, "booth-1"), PutResult::AlreadyStored);
  ASSERT_EQ(store.list().size(), 1u);
  const auto r = store.find(p.scan_id());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->booth_id, "booth-1");
  EXPECT_EQ(r->status, "received");
  EXPECT_EQ(r->bytes, static_cast<int64_t>(p.files(0).data().size() + 3));
  EXPECT_EQ(wire::packScanDir(store.dirOf(p.scan_id())).SerializeAsString(), p.SerializeAsString());
  EXPECT_TRUE(fs::is_empty(root_ / ".incoming"));
}

TEST_F(StoreTest, ConcurrentDeliveriesOfOneScanStoreItOnce) {
  ScanStore store(root_);
  const auto p = makePackage(std::string(1 << 20, 'x'));
  std::atomic<int> stored{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&] {
      if (store.put(p, "booth-1") == PutResult::Stored)
        ++stored;
    });
  }
  for (auto& t : threads)
    t.join();
  EXPECT_EQ(stored, 1);
  EXPECT_EQ(store.list().size(), 1u);
}

TEST_F(StoreTest, ClaimsTheOldestReceivedScanAndRecordsTheOutcome) {
  ScanStore store(root_);
  const auto a = makePackage(), b = makePackage();
  store.put(a, "booth-1");
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  store.put(b, "booth-2");
  auto first = store.claimNext();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->scan_id, a.scan_id());
  EXPECT_EQ(first->status, "reconstructing");
  auto second = store.claimNext();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->scan_id, b.scan_id());
  EXPECT_FALSE(store.claimNext());
  store.finish(a.scan_id(), true, "");
  store.finish(b.scan_id(), false, "front view: segmentation: no subject");
  EXPECT_EQ(store.find(a.scan_id())->status, "done");
  EXPECT_EQ(store.find(b.scan_id())->status, "failed");
  EXPECT_EQ(store.find(b.scan_id())->error, "front view: segmentation: no subject");
}

TEST_F(StoreTest, RecoversFromACrashAtAnyPointOfAPut) {
  const auto indexed = makePackage(), unindexed = makePackage(), claimed = makePackage();
  {
    ScanStore store(root_);
    store.put(indexed, "booth-1");
    store.put(claimed, "booth-1");
    ASSERT_TRUE(store.claimNext());  // `indexed` is now reconstructing…
    ASSERT_TRUE(store.claimNext());  // …and so is `claimed`
    store.finish(indexed.scan_id(), true, "");
  }
  // A crash after the rename, before the index row; and one half-way through writing.
  wire::writePackage(unindexed, root_ / "scans" / unindexed.scan_id());
  fs::create_directories(root_ / ".incoming/half-written");
  ScanStore store(root_);
  EXPECT_TRUE(fs::is_empty(root_ / ".incoming"));
  EXPECT_EQ(store.list().size(), 3u);
  EXPECT_EQ(store.find(unindexed.scan_id())->status, "received");
  EXPECT_EQ(store.find(claimed.scan_id())->status, "received");  // reconstructed again
  EXPECT_EQ(store.find(indexed.scan_id())->status, "done");
  EXPECT_EQ(store.put(unindexed, "booth-1"), PutResult::AlreadyStored);
}

// A transient fault's scan waits its turn: not claimed before it is due, then claimed again.
TEST_F(StoreTest, ARetryingScanIsClaimedWhenDue) {
  ScanStore store(root_);
  const auto p = makePackage();
  store.put(p, "booth-1");
  ASSERT_TRUE(store.claimNext());
  store.retryLater(p.scan_id(), "writing the outputs: No space left on device",
                   std::chrono::milliseconds(300));
  EXPECT_EQ(store.find(p.scan_id())->status, "retrying");
  EXPECT_FALSE(store.claimNext());
  ASSERT_TRUE(store.nextRetryUnixMs());
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  const auto again = store.claimNext();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->attempts, 2);
  EXPECT_FALSE(store.nextRetryUnixMs());
}

// Erasure: the scan's directory and index entry go, a tombstone stays; the scan sent again
// is not stored anew; a host stopped half-way removes the rest at its next start.
TEST_F(StoreTest, AnErasedScanIsGoneAndNotStoredAgain) {
  const auto p = makePackage(), q = makePackage();
  {
    ScanStore store(root_);
    store.put(p, "booth-1");
    store.put(q, "booth-1");
    std::ofstream(store.dirOf(p.scan_id()) / "model.wrl") << "#VRML V2.0 utf8\n";
    const std::string said = store.erase(p.scan_id());
    EXPECT_NE(said.find("erased scan " + p.scan_id() + " (booth booth-1): 3 files"),
              std::string::npos)
        << said;
    EXPECT_FALSE(fs::exists(store.dirOf(p.scan_id())));
    EXPECT_FALSE(store.find(p.scan_id()));
    EXPECT_TRUE(store.erased(p.scan_id()));
    EXPECT_EQ(store.put(p, "booth-1"), PutResult::Erased);
    EXPECT_FALSE(fs::exists(store.dirOf(p.scan_id())));
    EXPECT_THROW(store.erase(p.scan_id()), StoreError);
    EXPECT_THROW(store.erase(scan::newScanId()), StoreError);
    ASSERT_TRUE(store.claimNext());  // q is being reconstructed: not now
    EXPECT_THROW(store.erase(q.scan_id()), StoreError);
  }
  // As if the host had stopped between the tombstone and the files.
  wire::writePackage(p, root_ / "scans" / p.scan_id());
  ScanStore store(root_);
  EXPECT_FALSE(fs::exists(store.dirOf(p.scan_id())));
  EXPECT_FALSE(store.find(p.scan_id()));
  EXPECT_EQ(store.list().size(), 1u);
}

// Retention: raw captures once the model is made; colour photographs and whole scans after
// their days (the manifest then names no colour image); scans still to be made are left.
TEST_F(StoreTest, RetentionRemovesWhatThePolicySaysAndNothingElse) {
  ScanStore store(root_);
  auto withViews = [&] {
    scan::Manifest m;
    m.scan_id = scan::newScanId();
    scan::View& v = m.views[scan::ViewId::Front];
    v.camera = "front";
    v.size = {64, 48};
    v.mask = "front_mask.png";
    v.colour = "front_colour.jpg";
    v.overlay = "front_overlay.jpg";
    wire::v1::ScanPackage p;
    p.set_scan_id(m.scan_id);
    for (const auto& [name, data] : {std::pair{"manifest.json", scan::toJson(m)},
                                     {"front_colour.jpg", "c"},
                                     {"front_overlay.jpg", "o"},
                                     {"front_mask.png", "m"},
                                     {"raw/front.jpg", "r"}}) {
      auto* f = p.add_files();
      f->set_name(name);
      f->set_data(data);
    }
    return p;
  };
  const auto done = withViews(), waiting = withViews();
  store.put(done, "booth-1");
  store.put(waiting, "booth-1");
  ASSERT_TRUE(store.claimNext());
  store.finish(done.scan_id(), true, "");
  const int64_t now = store.find(done.scan_id())->received_unix_ms;
  constexpr int64_t kDay = 24LL * 3600 * 1000;

  EXPECT_TRUE(store.sweep({}, now).empty());
  auto removed = store.sweep({.raw_after_model = true}, now);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_FALSE(fs::exists(store.dirOf(done.scan_id()) / "raw"));
  EXPECT_TRUE(fs::exists(store.dirOf(waiting.scan_id()) / "raw")) << "not made yet";

  EXPECT_TRUE(store.sweep({.colour_days = 2}, now + kDay).empty());
  removed = store.sweep({.colour_days = 2}, now + 2 * kDay);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_NE(removed[0].find("2 colour and overlay images removed"), std::string::npos);
  const fs::path dir = store.dirOf(done.scan_id());
  EXPECT_FALSE(fs::exists(dir / "front_colour.jpg"));
  EXPECT_FALSE(fs::exists(dir / "front_overlay.jpg"));
  EXPECT_TRUE(fs::exists(dir / "front_mask.png"));
  EXPECT_TRUE(scan::readManifest(dir).views.at(scan::ViewId::Front).colour.empty());

  removed = store.sweep({.scan_days = 7}, now + 7 * kDay);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_NE(removed[0].find("erased scan " + done.scan_id()), std::string::npos) << removed[0];
  EXPECT_TRUE(store.erased(done.scan_id()));
  EXPECT_TRUE(store.find(waiting.scan_id()));
}

TEST_F(StoreTest, UnusableRootIsNamed) {
  fs::create_directories(root_);
  { std::ofstream(root_ / "file") << "x"; }
  try {
    ScanStore store(root_ / "file");
    ADD_FAILURE() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find((root_ / "file").string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodybooth::server
