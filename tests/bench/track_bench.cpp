// Tracking benchmark: one 640×480 frame of the sample's tracking sequence, segmented against
// the plate and both arms tracked (what `bodybooth-host track` does per frame), beside a
// memcpy of the frame's bytes measured in the same run. Run:
//   taskset -c 1 build/bench/tests/bench/track_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/silhouette.hpp"
#include "appliance/vision/tracking.hpp"
#include "common/sys/memory.hpp"

namespace {
using namespace bodybooth::vision;

struct Sequence {
  cv::Mat plate, frame;
  std::array<ArmModel, 2> arms;
};

const Sequence& sequence() {
  static const Sequence s = [] {
    const std::string dir = BODYBOOTH_SAMPLE_DIR;
    Sequence out;
    out.plate = cv::imread(dir + "/images/background_front.jpg");
    cv::resize(out.plate, out.plate, {640, 480}, 0, 0, cv::INTER_AREA);
    out.frame = cv::imread(dir + "/tracking/frames/f012.jpg");
    // The sample's shoulders and arm lengths at half size (from its scan).
    out.arms[0] = {{344.5, 232.7}, 38.0, 40.2, 26.0, 1};
    out.arms[1] = {{293.5, 232.6}, 35.3, 38.6, 27.0, -1};
    return out;
  }();
  return s;
}

void BM_MemcpyFloor(benchmark::State& state) {
  const cv::Mat& src = sequence().frame;
  cv::Mat dst(src.size(), src.type());
  for (auto _ : state) {
    std::memcpy(dst.data, src.data, src.total() * src.elemSize());
    benchmark::DoNotOptimize(dst.data);
  }
}
BENCHMARK(BM_MemcpyFloor)->Unit(benchmark::kMicrosecond);

void BM_TrackFrame(benchmark::State& state) {
  const Sequence& s = sequence();
  const SegmentationOptions seg;
  const SilhouetteOptions sil;
  const BackgroundModel model = BackgroundModel::fromPlate(s.plate, seg);
  for (auto _ : state) {
    const SilhouetteResult r = silhouetteOfFrame(model, s.frame, seg, sil);
    if (!r.silhouette) {
      state.SkipWithError("no subject in the benchmark frame");
      break;
    }
    for (const ArmModel& arm : s.arms)
      benchmark::DoNotOptimize(trackArm(r.silhouette->mask, arm, {}));
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMicrosecond);

void BM_TrackArmsOnly(benchmark::State& state) {
  const Sequence& s = sequence();
  const SegmentationOptions seg;
  const BackgroundModel model = BackgroundModel::fromPlate(s.plate, seg);
  const SilhouetteResult r = silhouetteOfFrame(model, s.frame, seg, {});
  for (auto _ : state) {
    for (const ArmModel& arm : s.arms)
      benchmark::DoNotOptimize(trackArm(r.silhouette->mask, arm, {}));
  }
}
BENCHMARK(BM_TrackArmsOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  bodybooth::sys::retainFreedMemory();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
