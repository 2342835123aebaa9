// The booth and the host over loopback TLS, in process: from the last capture to the model on
// the host's disk (on-device processing, spool, upload, store, reconstruction without
// texture); upload throughput with 20 booths at once; and the peak RSS of bodyboothd
// processing a 1920×1080 scan. Each beside a floor measured in the same run: a memcpy of the
// capture, the packages written and fsynced to disk without the link, and the daemon's RSS
// doing nothing (--version). Run:
//   build/bench/tests/bench/link_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "appliance/pipeline/process_capture.hpp"
#include "appliance/uplink/uplink.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/sys/memory.hpp"
#include "common/wire/package.hpp"
#include "host/calib/calibrate.hpp"
#include "host/server/server.hpp"

namespace {
namespace fs = std::filesystem;
using namespace bodybooth;
using namespace std::chrono_literals;

constexpr int kBooths = 20;
constexpr int kScansPerBooth = 2;

struct Fixture {
  fs::path root;
  pipeline::CaptureImages capture;
  fs::path package_dir;  // one processed scan with its raw captures
  size_t package_bytes = 0;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    const fs::path sample = BODYBOOTH_SAMPLE_DIR;
    out.root = fs::temp_directory_path() / ("bodybooth-link-bench-" + std::to_string(::getpid()));
    fs::remove_all(out.root);
    fs::create_directories(out.root);
    const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
    const fs::path pki = out.root / "pki";
    std::string cmd =
        certs + "ca " + pki.string() + " && " + certs + "host " + pki.string() + " host-1";
    for (int i = 0; i <= kBooths; ++i)
      cmd += " && " + certs + "booth " + pki.string() + " booth-" + std::to_string(i);
    if (std::system((cmd + " > /dev/null").c_str()) != 0)
      throw std::runtime_error("bodybooth-certs failed");
    std::vector<scan::StepError> errors;
    out.capture = pipeline::loadCapture(sample, errors);
    const calib::Cube cube = calib::loadCube(sample / "calib/cube_marks.json");
    scan::writeFileAtomic(
        out.root / "cameras.json",
        calib::camerasJson(
            {calib::calibrateFromImage(cube, "front", sample / "images/cube_front.jpg"),
             calib::calibrateFromImage(cube, "side", sample / "images/cube_side.jpg")}));
    out.package_dir = out.root / "package";
    pipeline::processCapture(out.capture, out.package_dir, {}, errors);
    fs::create_directories(out.package_dir / "raw");
    for (const char* name : {"tpose_front.jpg", "tpose_side.jpg", "joint_front.jpg",
                             "armsside_front.jpg", "background_front.jpg", "background_side.jpg"})
      fs::copy_file(sample / "images" / name, out.package_dir / "raw" / name);
    for (const auto& e : fs::recursive_directory_iterator(out.package_dir))
      if (e.is_regular_file())
        out.package_bytes += e.file_size();
    return out;
  }();
  return f;
}

// A host server in its own thread.
struct Host {
  std::unique_ptr<server::ScanStore> store;
  std::unique_ptr<server::Server> server;
  std::thread thread;
  Host(const fs::path& dir, int workers, bool textured = false) {
    const Fixture& f = fixture();
    server::ServerConfig c;
    c.listen_address = "127.0.0.1";
    c.port = 0;
    c.store_dir = dir;
    c.cameras = f.root / "cameras.json";
    c.tls = {f.root / "pki/ca.crt", f.root / "pki/host-1.crt", f.root / "pki/host-1.key", {}};
    c.workers = workers;
    c.textured = textured;
    store = std::make_unique<server::ScanStore>(dir);
    server = std::make_unique<server::Server>(c, *store);
    thread = std::thread([this] { server->run(); });
  }
  ~Host() {
    server->stop();
    thread.join();
  }
};

uplink::UplinkConfig boothConfig(int booth, uint16_t port, const fs::path& spool) {
  const Fixture& f = fixture();
  const std::string id = "booth-" + std::to_string(booth);
  uplink::UplinkConfig u;
  u.host = "127.0.0.1";
  u.port = port;
  u.tls = {
      f.root / "pki/ca.crt", f.root / "pki" / (id + ".crt"), f.root / "pki" / (id + ".key"), {}};
  u.booth_id = id;
  u.spool_dir = spool;
  return u;
}

// A copy of the package under a new scan id, spooled as the session spools it.
std::string spoolCopy(const fs::path& spool) {
  scan::Manifest m = scan::readManifest(fixture().package_dir);
  m.scan_id = scan::newScanId();
  const fs::path work = spool / (".incoming-" + m.scan_id);
  fs::copy(fixture().package_dir, work, fs::copy_options::recursive);
  scan::writeManifest(work, m);
  fs::rename(work, spool / m.scan_id);
  return m.scan_id;
}

void BM_MemcpyFloorCapture(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<cv::Mat> copies;
  std::vector<const cv::Mat*> images = {&f.capture.background_front, &f.capture.background_side};
  for (const auto& [view, image] : f.capture.views)
    images.push_back(&image);
  copies.resize(images.size());
  size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (size_t i = 0; i < images.size(); ++i) {
      copies[i].create(images[i]->size(), images[i]->type());
      std::memcpy(copies[i].data, images[i]->data, images[i]->total() * images[i]->elemSize());
      bytes += images[i]->total() * images[i]->elemSize();
    }
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_MemcpyFloorCapture)->Unit(benchmark::kMillisecond);

// Last capture → model.wrl on the host's disk: processCapture on the appliance, the package
// spooled, uploaded, acknowledged, stored and reconstructed by the host (the whole body;
// without and with texture).
void BM_CaptureToModelOnHost(benchmark::State& state) {
  const Fixture& f = fixture();
  const fs::path dir = f.root / "capture-to-model";
  fs::remove_all(dir);
  fs::create_directories(dir / "spool");
  Host host(dir / "store", 1, state.range(0) != 0);
  uplink::Uplink up(boothConfig(0, host.server->port(), dir / "spool"), nullptr);
  up.start();
  while (!up.stats().connected)
    std::this_thread::sleep_for(1ms);
  for (auto _ : state) {
    const fs::path work = dir / "spool" / (".incoming-" + scan::newScanId());
    const scan::Manifest m = pipeline::processCapture(f.capture, work, {});
    fs::rename(work, dir / "spool" / m.scan_id);
    up.wake();
    for (;;) {
      const auto r = host.store->find(m.scan_id);
      if (r && (r->status == "done" || r->status == "failed"))
        break;
      std::this_thread::sleep_for(200us);
    }
  }
}
BENCHMARK(BM_CaptureToModelOnHost)
    ->ArgName("textured")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The floor of the upload: the same packages written and fsynced as the store writes them.
void BM_DiskFloorPackages(benchmark::State& state) {
  const Fixture& f = fixture();
  const fs::path dir = f.root / "disk-floor";
  const wire::v1::ScanPackage p = wire::packScanDir(f.package_dir);
  int n = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBooths * kScansPerBooth; ++i)
      wire::writePackage(p, dir / std::to_string(n++));
    state.PauseTiming();
    fs::remove_all(dir);
    state.ResumeTiming();
  }
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * kBooths * kScansPerBooth * f.package_bytes));
  state.SetItemsProcessed(state.iterations() * kBooths * kScansPerBooth);
}
BENCHMARK(BM_DiskFloorPackages)->Unit(benchmark::kMillisecond)->UseRealTime();

// 20 booths connected at once, each with kScansPerBooth scans spooled: all delivered.
void BM_Upload20Booths(benchmark::State& state) {
  const Fixture& f = fixture();
  const fs::path dir = f.root / "upload";
  fs::remove_all(dir);
  Host host(dir / "store", 0);
  std::vector<std::unique_ptr<uplink::Uplink>> booths;
  for (int b = 1; b <= kBooths; ++b) {
    const fs::path spool = dir / ("spool-" + std::to_string(b));
    fs::create_directories(spool);
    booths.push_back(
        std::make_unique<uplink::Uplink>(boothConfig(b, host.server->port(), spool), nullptr));
    booths.back()->start();
  }
  int delivered = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (int b = 1; b <= kBooths; ++b)
      for (int i = 0; i < kScansPerBooth; ++i)
        spoolCopy(dir / ("spool-" + std::to_string(b)));
    state.ResumeTiming();
    for (auto& u : booths)
      u->wake();
    delivered += kBooths * kScansPerBooth;
    for (;;) {
      int uploaded = 0;
      for (auto& u : booths)
        uploaded += u->stats().uploaded;
      if (uploaded >= delivered)
        break;
      std::this_thread::sleep_for(1ms);
    }
  }
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * kBooths * kScansPerBooth * f.package_bytes));
  state.SetItemsProcessed(state.iterations() * kBooths * kScansPerBooth);
}
BENCHMARK(BM_Upload20Booths)->Unit(benchmark::kMillisecond)->UseRealTime();

// Peak RSS of a program, in MB: the largest VmHWM read from /proc while it runs. VmHWM is
// the high-water mark of the program's own address space (wait4's ru_maxrss would count the
// forked copy of this benchmark before exec), so a read after the peak gives the peak.
double peakRssMb(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const std::string status_file = "/proc/" + std::to_string(pid) + "/status";
  long peak_kb = 0;
  int status = 0;
  const std::string program = fs::path(args[0]).filename().string().substr(0, 15);
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    std::ifstream in(status_file);
    std::string line;
    bool exec_done = false;  // before exec, the child is a copy of this benchmark
    while (std::getline(in, line)) {
      if (line.rfind("Name:", 0) == 0)
        exec_done = line.find(program) != std::string::npos;
      if (exec_done && line.rfind("VmHWM:", 0) == 0)
        peak_kb = std::max(peak_kb, std::stol(line.substr(6)));
    }
    std::this_thread::sleep_for(2ms);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(args[0] + " failed");
  return static_cast<double>(peak_kb) / 1024.0;
}

// bodyboothd scanning the sample scaled to 1920×1080 (the booth's full resolution): one
// button press, the whole scan, spooled; its peak RSS beside `bodyboothd --version`'s.
void BM_DaemonPeakRss1080p(benchmark::State& state) {
  const Fixture& f = fixture();
  const fs::path dir = f.root / "rss";
  fs::create_directories(dir / "capture/images");
  for (const auto& e : fs::directory_iterator(fs::path(BODYBOOTH_SAMPLE_DIR) / "images")) {
    cv::Mat image = cv::imread(e.path().string());
    cv::resize(image, image, {1920, 1080}, 0, 0, cv::INTER_LINEAR);
    cv::imwrite((dir / "capture/images" / e.path().filename()).string(), image);
  }
  std::ofstream(dir / "booth.yaml")
      << "spool_dir: " << (dir / "spool").string()
      << "\ncameras: {backend: replay, replay_dir: " << (dir / "capture").string()
      << "}\ngpio: {backend: script, presses_ms: [50]}\n"
         "scan: {countdown_ms: 10}\nexit_after_scans: 1\n";
  double rss = 0, floor = 0;
  for (auto _ : state) {
    rss = peakRssMb({BODYBOOTHD, "--config", (dir / "booth.yaml").string()});
    floor = peakRssMb({BODYBOOTHD, "--version"});
  }
  state.counters["peak_rss_MB"] = rss;
  state.counters["floor_rss_MB"] = floor;
  fs::remove_all(dir / "spool");
}
BENCHMARK(BM_DaemonPeakRss1080p)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  fs::remove_all(fixture().root);
  return 0;
}
