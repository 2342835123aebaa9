// Tracking benchmark: one 640×480 frame of the sample's tracking sequence tracked by
// vision::BodyTracker (segmented against the plate, both arms and the head: what `bodybooth-host
// track` and the booth's tracking mode do per frame), beside a memcpy of the frame's bytes
// measured in the same run. Run:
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
  TrackingModel model;
};

const Sequence& sequence() {
  static const Sequence s = [] {
    const std::string dir = BODYBOOTH_SAMPLE_DIR;
    Sequence out;
    out.plate = cv::imread(dir + "/images/background_front.jpg");
    cv::resize(out.plate, out.plate, {640, 480}, 0, 0, cv::INTER_AREA);
    out.frame = cv::imread(dir + "/tracking/frames/f012.jpg");
    // The sample's shoulders, arm lengths, neck, head top and legs' band at half size (from
    // its scan).
    out.model.arms[0] = {{344.5, 232.7}, 38.0, 40.2, 26.0, 1};
    out.model.arms[1] = {{293.5, 232.6}, 35.3, 38.6, 27.0, -1};
    out.model.neck = {319.8, 212.0};
    out.model.head_top = {321.2, 177.0};
    out.model.legs = RowBand{378, 400, 319.1, 70.6};
    out.model.width = 640;
    out.model.height = 480;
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
  BodyTracker tracker(s.plate, s.model);
  if (!tracker.track(s.frame).silhouette.data) {
    state.SkipWithError("no subject in the benchmark frame");
    return;
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(tracker.track(s.frame));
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
    for (const ArmModel& arm : s.model.arms)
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
