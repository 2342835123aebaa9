// The host's scan store: durable, idempotent puts, the index, claims in order, and recovery
// from each point a crash can interrupt a put.
#include "host/server/store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "common/scan/manifest.hpp"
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
