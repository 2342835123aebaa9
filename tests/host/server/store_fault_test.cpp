// The host against its own storage failing, on a real file system: each test's store is a
// small tmpfs in a private mount namespace, filled to the last byte or made unwritable (its
// directories' write permission taken away, the process holding no capability to override
// it) while booths upload over loopback. The host never ends, tells the booths when to come
// back (and they wait that long), retries what its fault interrupted, and finishes every
// scan once the storage is back; no temporary file is left.
#include <linux/capability.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/syscall.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "common/wire/package.hpp"
#include "host/server/control.hpp"
#include "tests/host/server/link_fixture.hpp"

namespace bodybooth {
namespace {
using namespace testing_support;

// Why this process cannot mount its own file systems ("" when it can): entered once, before
// any test starts a thread (a user namespace needs a single-threaded process, and the threads
// started later inherit the capabilities dropped here).
std::string g_no_mounts = "not tried";

class PrivateMounts : public ::testing::Environment {
 public:
  void SetUp() override {
    const uid_t uid = ::getuid();
    const gid_t gid = ::getgid();
    const int flags = uid == 0 ? CLONE_NEWNS : CLONE_NEWUSER | CLONE_NEWNS;
    if (::unshare(flags) != 0) {
      g_no_mounts = std::string("unshare: ") + std::strerror(errno);
      return;
    }
    if (uid != 0) {
      std::ofstream("/proc/self/setgroups") << "deny";
      std::ofstream("/proc/self/uid_map") << "0 " << uid << " 1";
      std::ofstream("/proc/self/gid_map") << "0 " << gid << " 1";
    }
    // Mounts made here stay in this process's namespace.
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
      g_no_mounts = std::string("making / private: ") + std::strerror(errno);
      return;
    }
    // File permissions apply to this process as to the service's own user.
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct caps[2]{};
    const uint32_t dac = 1u << CAP_DAC_OVERRIDE | 1u << CAP_DAC_READ_SEARCH | 1u << CAP_FOWNER;
    if (::syscall(SYS_capget, &header, caps) != 0) {
      g_no_mounts = std::string("capget: ") + std::strerror(errno);
      return;
    }
    caps[0].effective &= ~dac;
    if (::syscall(SYS_capset, &header, caps) != 0) {
      g_no_mounts = std::string("capset: ") + std::strerror(errno);
      return;
    }
    g_no_mounts.clear();
  }
};
const auto* const g_mounts = ::testing::AddGlobalTestEnvironment(new PrivateMounts);

class StoreFaultTest : public LinkFixture {
 protected:
  void SetUp() override {
    if (!g_no_mounts.empty())
      GTEST_SKIP() << "needs a private mount namespace: " << g_no_mounts;
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_ / "spool");
    fs::create_directories(store());
    ASSERT_EQ(::mount("tmpfs", store().c_str(), "tmpfs", 0, "size=160m"), 0)
        << std::strerror(errno);
  }
  void TearDown() override {
    stopServer();
    if (g_no_mounts.empty())
      ::umount2(store().c_str(), MNT_DETACH);
  }

  fs::path store() const { return dir_ / "store"; }

  server::ServerConfig faultConfig() const {
    server::ServerConfig c = serverConfig();
    c.retry_first = 200ms;
    c.retry_max = 1600ms;
    return c;
  }

  // Fills the store's file system but for `spare` bytes.
  void fill(uint64_t spare = 0) {
    struct statvfs st {};
    ASSERT_EQ(::statvfs(store().c_str(), &st), 0);
    const uint64_t free_bytes = static_cast<uint64_t>(st.f_bavail) * st.f_frsize;
    ASSERT_GT(free_bytes, spare);
    std::ofstream filler(store() / "filler", std::ios::binary);
    const std::string block(1 << 16, 'x');
    uint64_t left = free_bytes - spare;
    while (left > 0 && filler) {
      const auto n = std::min<uint64_t>(left, block.size());
      filler.write(block.data(), static_cast<std::streamsize>(n));
      left -= n;
    }
  }
  void empty() { fs::remove(store() / "filler"); }

  // Every directory of the store writable or not (files already open stay writable, as the
  // index's are).
  void writable(bool yes) {
    std::vector<fs::path> dirs{store()};
    for (const auto& e : fs::recursive_directory_iterator(store())) {
      if (e.is_directory())
        dirs.push_back(e.path());
    }
    for (const auto& d : dirs) {
      fs::permissions(d, fs::perms::owner_write,
                      yes ? fs::perm_options::add : fs::perm_options::remove);
    }
  }

  // Nothing half-written anywhere in the store.
  void expectNoTemporaries() {
    for (const auto& e : fs::recursive_directory_iterator(store())) {
      EXPECT_NE(e.path().extension(), ".tmp") << e.path();
    }
    EXPECT_TRUE(fs::is_empty(store() / ".incoming"));
  }

  bool allDone(size_t n) {
    const auto list = store_->list();
    return list.size() == n &&
           std::all_of(list.begin(), list.end(), [](const auto& r) { return r.status == "done"; });
  }

  // A scan put into the store while no server runs (its worker would take it at once).
  std::string storeWithoutServer() {
    server::ScanStore s(store());
    const fs::path spooled = dir_ / "spool" / spoolScan(dir_ / "spool");
    const v1::ScanPackage package = wire::packScanDir(spooled);
    EXPECT_EQ(s.put(package, "booth-1"), server::PutResult::Stored);
    fs::remove_all(spooled);
    return package.scan_id();
  }

  v1::ControlReply listScans() {
    v1::ControlRequest req;
    req.mutable_list_scans();
    return server::control(dir_ / "host.sock", req, 10s);
  }
};

TEST_F(StoreFaultTest, AFullStoreDefersUploadsUntilSpaceComesBack) {
  startServer(faultConfig());
  fill();
  for (int i = 0; i < 3; ++i)
    spoolScan(dir_ / "spool");
  uplink::UplinkConfig booth = boothConfig("booth-1", dir_ / "spool");
  booth.backoff_max = 3000ms;
  uplink::Uplink up(booth, nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return up.stats().deferred >= 1; })) << up.stats().last_error;
  EXPECT_NE(up.stats().last_error.find("the host cannot store the scan now"), std::string::npos)
      << up.stats().last_error;
  // The host and booth wait longer each time: 200, 400, 800, 1600 ms … — not a package
  // every few milliseconds.
  std::this_thread::sleep_for(3s);
  EXPECT_LE(up.stats().deferred, 6);
  EXPECT_EQ(up.stats().uploaded, 0);
  EXPECT_EQ(up.stats().connections, 1) << "the link stays up while the host defers";
  const v1::ControlReply listed = listScans();
  EXPECT_TRUE(listed.ok()) << listed.message();  // the control socket is still served

  empty();
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 3; }, 60s)) << up.stats().last_error;
  ASSERT_TRUE(waitFor([&] { return allDone(3); }, 90s));
  for (const auto& r : store_->list()) {
    EXPECT_TRUE(fs::exists(store_->dirOf(r.scan_id) / "model.wrl")) << r.scan_id;
  }
  expectNoTemporaries();
}

TEST_F(StoreFaultTest, AnUnwritableStoreIsServedAndRecoversWhenWritableAgain) {
  startServer(faultConfig());
  spoolScan(dir_ / "spool");
  uplink::Uplink up(boothConfig("booth-1", dir_ / "spool"), nullptr);
  up.start();
  ASSERT_TRUE(waitFor([&] { return allDone(1); }, 60s)) << up.stats().last_error;

  writable(false);
  spoolScan(dir_ / "spool");
  spoolScan(dir_ / "spool");
  up.wake();
  ASSERT_TRUE(waitFor([&] { return up.stats().deferred >= 2; })) << up.stats().last_error;
  EXPECT_NE(up.stats().last_error.find("Permission denied"), std::string::npos)
      << up.stats().last_error;
  const v1::ControlReply listed = listScans();
  ASSERT_TRUE(listed.ok()) << listed.message();
  EXPECT_EQ(listed.scans_size(), 1);

  writable(true);
  ASSERT_TRUE(waitFor([&] { return up.stats().uploaded == 3; }, 60s)) << up.stats().last_error;
  ASSERT_TRUE(waitFor([&] { return allDone(3); }, 90s));
  expectNoTemporaries();
}

TEST_F(StoreFaultTest, AFullStoreDuringReconstructionIsRetriedNotFailed) {
  // Then the store fills so far that the index can still be written but not the model.
  const std::string id = storeWithoutServer();
  fill(512 << 10);
  startServer(faultConfig());
  ASSERT_TRUE(waitFor([&] {
    const auto r = store_->find(id);
    return r && r->status == "retrying" && r->attempts >= 2;
  }));
  const auto r = store_->find(id);
  EXPECT_NE(r->error.find("No space left on device"), std::string::npos) << r->error;
  EXPECT_FALSE(fs::exists(store_->dirOf(id) / "model.wrl")) << "status and files agree";
  expectNoTemporaries();

  // A restart keeps it retrying; space back, it is done.
  stopServer();
  startServer(faultConfig());
  empty();
  ASSERT_TRUE(waitFor([&] { return allDone(1); }, 60s)) << store_->find(id)->error;
  EXPECT_TRUE(fs::exists(store_->dirOf(id) / "model.wrl"));
  EXPECT_TRUE(fs::exists(store_->dirOf(id) / "measurements.json"));
  expectNoTemporaries();
}

TEST_F(StoreFaultTest, AFullStoreAtTheWorkersClaimNeverEndsTheHost) {
  // A scan due for a retry in a moment, when the store is full.
  const std::string id = storeWithoutServer();
  {
    server::ScanStore s(store());
    s.retryLater(id, "an earlier fault", 1500ms);
  }
  startServer(faultConfig());
  fill();
  std::this_thread::sleep_for(2500ms);
  EXPECT_NE(store_->find(id)->status, "done");
  const v1::ControlReply listed = listScans();
  EXPECT_TRUE(listed.ok()) << listed.message();
  empty();
  ASSERT_TRUE(waitFor([&] { return allDone(1); }, 60s)) << store_->find(id)->error;
  expectNoTemporaries();
}

}  // namespace
}  // namespace bodybooth
