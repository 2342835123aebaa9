// Host benchmarks on the sample booth: the scan is processed and the cameras calibrated once
// (as `bodybooth-appliance process` and `bodybooth-host calibrate` would), then each stage of
// `reconstruct` runs beside a floor measured in the same run: a memcpy of the scan's three
// mask images and the PNG decoding of them. Run:
//   build/bench/tests/bench/recon_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/sys/memory.hpp"
#include "host/calib/calibrate.hpp"
#include "host/export/gltf.hpp"
#include "host/export/mesh.hpp"
#include "host/export/texture.hpp"
#include "host/export/vrml.hpp"
#include "host/export/x3d.hpp"
#include "host/pipeline/reconstruct_scan.hpp"

namespace {
namespace fs = std::filesystem;
using namespace bodybooth;

struct Sample {
  fs::path root;
  std::map<std::string, camera::Camera> cameras;
  recon::BodyInput input;
  exporter::TextureInput texture;
};

const Sample& sample() {
  static const Sample s = [] {
    Sample out;
    const fs::path dir = BODYBOOTH_SAMPLE_DIR;
    out.root = fs::temp_directory_path() / ("bodybooth-recon-bench-" + std::to_string(::getpid()));
    fs::remove_all(out.root);
    std::vector<scan::StepError> errors;
    const auto m =
        pipeline::processCapture(pipeline::loadCapture(dir, errors), out.root / "scan", {}, errors);
    const calib::Cube cube = calib::loadCube(dir / "calib/cube_marks.json");
    scan::writeFileAtomic(
        out.root / "cameras.json",
        calib::camerasJson(
            {calib::calibrateFromImage(cube, "front", dir / "images/cube_front.jpg"),
             calib::calibrateFromImage(cube, "side", dir / "images/cube_side.jpg")}));
    out.cameras = camera::readCameras(out.root / "cameras.json");
    auto view = [&](scan::ViewId id) {
      recon::ViewInput v;
      v.mask = scan::readMask(out.root / "scan", id, m.views.at(id));
      v.joints = m.views.at(id).joints;
      v.cut_row = m.views.at(id).cut_row;
      return v;
    };
    out.input = {view(scan::ViewId::Front), view(scan::ViewId::Side), view(scan::ViewId::ArmsSide)};
    auto colour = [&](scan::ViewId id) {
      return cv::imread((out.root / "scan" / m.views.at(id).colour).string());
    };
    out.texture.front = {colour(scan::ViewId::Front), out.input.front.mask,
                         &out.cameras.at("front")};
    out.texture.side = {colour(scan::ViewId::Side), out.input.side.mask, &out.cameras.at("side")};
    out.texture.arms_side = {colour(scan::ViewId::ArmsSide), out.input.arms_side.mask,
                             &out.cameras.at("front")};
    return out;
  }();
  return s;
}

void BM_MemcpyFloor(benchmark::State& state) {
  const Sample& s = sample();
  std::vector<cv::Mat> copies(3);
  for (auto _ : state) {
    int i = 0;
    for (const cv::Mat* m : {&s.input.front.mask, &s.input.side.mask, &s.input.arms_side.mask}) {
      copies[static_cast<size_t>(i)].create(m->size(), m->type());
      std::memcpy(copies[static_cast<size_t>(i++)].data, m->data, m->total());
    }
    benchmark::DoNotOptimize(copies[2].data);
  }
}
BENCHMARK(BM_MemcpyFloor)->Unit(benchmark::kMillisecond);

void BM_ReadMasksFloor(benchmark::State& state) {
  const Sample& s = sample();
  for (auto _ : state) {
    for (const char* f : {"front_mask.png", "side_mask.png", "arms_side_mask.png"})
      benchmark::DoNotOptimize(cv::imread((s.root / "scan" / f).string(), cv::IMREAD_GRAYSCALE));
  }
}
BENCHMARK(BM_ReadMasksFloor)->Unit(benchmark::kMillisecond);

void BM_ReconstructBody(benchmark::State& state) {
  const Sample& s = sample();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        recon::reconstructBody(s.input, s.cameras.at("front"), s.cameras.at("side"), {}));
  }
}
BENCHMARK(BM_ReconstructBody)->Unit(benchmark::kMillisecond);

void BM_MeshesAndVrml(benchmark::State& state) {
  const Sample& s = sample();
  const recon::Body body =
      recon::reconstructBody(s.input, s.cameras.at("front"), s.cameras.at("side"), {});
  for (auto _ : state) {
    const auto frame = exporter::humanoidFrame(body);
    const auto meshes = exporter::buildMeshes(body, frame);
    benchmark::DoNotOptimize(exporter::writeVrml(body, meshes, frame, {"bench", {}, {}}));
  }
}
BENCHMARK(BM_MeshesAndVrml)->Unit(benchmark::kMillisecond);

// The sample's body, its meshes, the texture input (the arms' poses left as they are) and the
// textures: what the texture and skinning stages start from.
struct Skinnable {
  recon::Body body;
  exporter::HumanoidFrame frame;
  std::vector<exporter::Mesh> meshes;
  exporter::TextureInput texture;
  std::vector<exporter::SegmentTexture> textures;
};
const Skinnable& skinnable() {
  static const Skinnable k = [] {
    const Sample& s = sample();
    Skinnable out;
    out.body = recon::reconstructBody(s.input, s.cameras.at("front"), s.cameras.at("side"), {});
    out.frame = exporter::humanoidFrame(out.body);
    out.meshes = exporter::buildMeshes(out.body, out.frame);
    out.texture = s.texture;
    for (const char* arm : {"l", "r"}) {
      out.texture.arms_side_pose[arm] = Eigen::Affine3d::Identity();
      out.texture.arm_mirror[arm] = Eigen::Affine3d::Identity();
    }
    out.textures = exporter::textureMeshes(out.meshes, out.frame, out.texture, {});
    return out;
  }();
  return k;
}

void BM_Texture(benchmark::State& state) {
  const Skinnable& k = skinnable();
  for (auto _ : state)
    benchmark::DoNotOptimize(exporter::textureMeshes(k.meshes, k.frame, k.texture, {}));
}
BENCHMARK(BM_Texture)->Unit(benchmark::kMillisecond);

void BM_SkinAndGlb(benchmark::State& state) {
  const Skinnable& k = skinnable();
  for (auto _ : state) {
    const auto skinned = exporter::buildSkinnedMesh(k.body, k.meshes, k.frame, k.textures);
    benchmark::DoNotOptimize(exporter::writeGlb(skinned, {"bench", "", nullptr, &k.frame}));
  }
}
BENCHMARK(BM_SkinAndGlb)->Unit(benchmark::kMillisecond);

void BM_X3d(benchmark::State& state) {
  const Skinnable& k = skinnable();
  const auto skinned = exporter::buildSkinnedMesh(k.body, k.meshes, k.frame, k.textures);
  for (auto _ : state)
    benchmark::DoNotOptimize(exporter::writeX3d(skinned, {"bench", {}}));
}
BENCHMARK(BM_X3d)->Unit(benchmark::kMillisecond);

// One scan as `bodybooth-host reconstruct` runs it: read, reconstruct, measure, write the
// model and measurements; without and with texture; without the preview pictures.
void BM_WholeScan(benchmark::State& state) {
  const Sample& s = sample();
  pipeline::ReconstructOptions options;
  options.textured = state.range(0) != 0;
  options.previews = false;
  for (auto _ : state) {
    const auto r = pipeline::reconstructScan(s.root / "scan", s.cameras, options);
    if (!r.ok)
      state.SkipWithError(r.error.c_str());
  }
}
BENCHMARK(BM_WholeScan)->Arg(0)->Arg(1)->ArgName("textured")->Unit(benchmark::kMillisecond);

// Batch throughput: four copies of the scan over `jobs` threads, with texture and previews
// (what `reconstruct --jobs N` does); reported as scans per second.
void BM_Batch(benchmark::State& state) {
  const Sample& s = sample();
  const int jobs = static_cast<int>(state.range(0));
  std::vector<fs::path> dirs;
  for (int i = 0; i < 4; ++i) {
    const fs::path d = s.root / ("batch-" + std::to_string(i));
    if (!fs::exists(d))
      fs::copy(s.root / "scan", d);
    dirs.push_back(d);
  }
  for (auto _ : state) {
    std::atomic<size_t> next{0};
    std::vector<std::jthread> pool;
    for (int t = 0; t < jobs; ++t) {
      pool.emplace_back([&] {
        for (size_t i = next++; i < dirs.size(); i = next++)
          pipeline::reconstructScan(dirs[i], s.cameras, {});
      });
    }
  }
  state.counters["scans_per_s"] =
      benchmark::Counter(static_cast<double>(dirs.size()) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->ArgName("jobs")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  bodybooth::sys::retainFreedMemory();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  std::error_code ignored;
  fs::remove_all(sample().root, ignored);
  return 0;
}
