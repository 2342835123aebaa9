// Vision benchmarks on the sample booth at 1280×960 and upscaled to 1920×1080, each beside a
// floor measured in the same run: a memcpy of the same image bytes, and OpenCV's MOG2
// background subtractor on the same frames. Run:
//   build/release/tests/bench/vision_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "appliance/vision/joints.hpp"
#include "appliance/vision/plate_kernel.hpp"
#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/silhouette.hpp"
#include "appliance/vision/skeleton.hpp"
#include "common/sys/memory.hpp"

namespace {
using namespace bodybooth::vision;

struct Frames {
  cv::Mat plate;
  cv::Mat tpose;
  cv::Mat joint;
};

const Frames& frames(int width) {
  static std::map<int, Frames> cache;
  auto it = cache.find(width);
  if (it != cache.end())
    return it->second;
  const std::string dir = std::string(BODYBOOTH_SAMPLE_DIR) + "/images/";
  Frames f{cv::imread(dir + "background_front.jpg"), cv::imread(dir + "tpose_front.jpg"),
           cv::imread(dir + "joint_front.jpg")};
  if (width == 1920) {
    // 1920×1080: scale to 1440×1080 and pad the sides with the plate's edge.
    for (cv::Mat* m : {&f.plate, &f.tpose, &f.joint}) {
      cv::Mat scaled;
      cv::resize(*m, scaled, {1440, 1080}, 0, 0, cv::INTER_LINEAR);
      cv::copyMakeBorder(scaled, *m, 0, 0, 240, 240, cv::BORDER_REPLICATE);
    }
  }
  return cache.emplace(width, std::move(f)).first->second;
}

// The background model of a frame set and the raw (uncleaned) mask of one of its images.
struct Segmented {
  BackgroundModel model;
  cv::Mat raw;
};
Segmented segmented(const Frames& f, const cv::Mat& image, const SegmentationOptions& so) {
  Segmented s{BackgroundModel::fromPlate(f.plate, so), {}};
  segment(s.model, image, so, s.raw);
  return s;
}

void BM_MemcpyFloor(benchmark::State& state) {
  const cv::Mat& src = frames(static_cast<int>(state.range(0))).tpose;
  cv::Mat dst(src.size(), src.type());
  for (auto _ : state) {
    std::memcpy(dst.data, src.data, src.total() * src.elemSize());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * src.total() * src.elemSize());
}

// Args: width, pre-filter size, and 1 to run as the pipeline does (the coarse pass, then full
// resolution in its region) or 0 for the whole frame.
void BM_Segmentation(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  SegmentationOptions o;
  o.prefilter_px = static_cast<int>(state.range(1));
  const bool in_region = state.range(2) != 0;
  const BackgroundModel model = BackgroundModel::fromPlate(f.plate, o);
  const cv::Rect whole(cv::Point(0, 0), f.tpose.size());
  cv::Mat mask;
  for (auto _ : state) {
    segment(model, f.tpose, o, mask, in_region ? findSubjectRegion(model, f.tpose, o) : whole);
    benchmark::DoNotOptimize(mask.data);
  }
  state.SetLabel(std::string("kernel ") + plateKernelName());
  state.SetBytesProcessed(state.iterations() * f.tpose.total() * f.tpose.elemSize());
}

// Each plate kernel this CPU runs, on its own over the whole frame (no pre-filter): the
// hand-vectorised ones and the portable loop (arm64's; on x86-64 built for SSE4.1).
void BM_PlateKernel(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  const auto& kernels = bodybooth::vision::detail::plateKernels();
  const size_t index = static_cast<size_t>(state.range(1));
  if (index >= kernels.size()) {
    state.SkipWithError("this CPU has fewer kernels");
    return;
  }
  const auto& k = kernels[index];
  SegmentationOptions o;
  o.prefilter_px = 1;
  const BackgroundModel model = BackgroundModel::fromPlate(f.plate, o);
  bodybooth::vision::detail::PlateThresholds t;
  for (int c = 0; c < 3; ++c)
    t.booth[c] = model.boothColour()[c];
  t.chroma2 = o.chroma_threshold * o.chroma_threshold;
  cv::Mat mask(f.tpose.size(), CV_8UC1);
  for (auto _ : state) {
    for (int y = 0; y < f.tpose.rows; ++y) {
      const uint8_t* frame = f.tpose.ptr<uint8_t>(y);
      const uint8_t* plate = model.filtered().ptr<uint8_t>(y);
      uint8_t* out = mask.ptr<uint8_t>(y);
      const int done = k.kernel(frame, plate, out, f.tpose.cols, t);
      kernels.back().kernel(frame + 3 * done, plate + 3 * done, out + done, f.tpose.cols - done, t);
    }
    benchmark::DoNotOptimize(mask.data);
  }
  state.SetLabel(k.name);
  state.SetBytesProcessed(state.iterations() * f.tpose.total() * f.tpose.elemSize());
}

void BM_Mog2(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  auto mog = cv::createBackgroundSubtractorMOG2(500, 16.0, false);
  cv::Mat mask;
  mog->apply(f.plate, mask, 1.0);
  for (auto _ : state) {
    mog->apply(f.tpose, mask, 0.0);
    benchmark::DoNotOptimize(mask.data);
  }
}

void BM_Silhouette(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  const SegmentationOptions so;
  const Segmented seg = segmented(f, f.tpose, so);
  SilhouetteOptions o;
  const cv::Rect region = findSubjectRegion(seg.model, f.tpose, so);
  for (auto _ : state) {
    cv::Mat cleaned = cleanMask(seg.raw, o, region);
    refineSilhouette(seg.model, f.tpose, so, cleaned, region);
    benchmark::DoNotOptimize(extractSilhouette(cleaned, o));
  }
}

// What the light's drift adds to silhouetteOfFrame: the gains measured on the frame and the
// plate at the coarse pass's scale, then taken out of the coarse frame and of the subject's
// region (a warmer light than the plate's, so that the division runs).
void BM_LightDrift(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  const SegmentationOptions so;
  const BackgroundModel model = BackgroundModel::fromPlate(f.plate, so);
  cv::Mat warmer;
  cv::multiply(f.tpose, cv::Scalar(0.95, 1.0, 1.04), warmer);
  const cv::Mat coarse = coarseFrame(warmer, so);
  const cv::Rect region = findSubjectRegion(model, f.tpose, so);
  for (auto _ : state) {
    const LightDrift d = estimateLightDrift(model.coarse(), coarse, so.light_drift);
    benchmark::DoNotOptimize(compensateLightDrift(coarse, d, so.light_drift));
    benchmark::DoNotOptimize(compensateLightDrift(warmer, d, so.light_drift, region));
  }
}

void BM_ChamferSkeleton(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  const cv::Mat mask =
      cleanMask(segmented(f, f.joint, SegmentationOptions{}).raw, SilhouetteOptions{});
  const cv::Rect roi = cv::boundingRect(mask);
  for (auto _ : state) {
    benchmark::DoNotOptimize(localMaxima(chamferDistance34(mask(roi)), 6).data);
  }
}

void BM_CvDistanceTransformFullFrame(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  const cv::Mat raw = segmented(f, f.joint, SegmentationOptions{}).raw;
  cv::Mat dist;
  for (auto _ : state) {
    cv::distanceTransform(raw, dist, cv::DIST_L2, 3);
    benchmark::DoNotOptimize(dist.data);
  }
}

// The whole per-view pipeline, segmentation to joints, for the front view with arm lengths.
void BM_FrontViewPipeline(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  SegmentationOptions so;
  SilhouetteOptions sil;
  JointOptions jo;
  const BackgroundModel model = BackgroundModel::fromPlate(f.plate, so);
  const double scale = f.tpose.rows / 960.0;
  BodyParameters body;
  body.left = ArmLengths{74.0 * scale, 77.0 * scale, 58.0 * scale};
  body.right = body.left;
  for (auto _ : state) {
    const SilhouetteResult s = silhouetteOfFrame(model, f.tpose, so, sil);
    ViewAnalysis a = analyseTPose(*s.silhouette, jo);
    locateArmJoints(*s.silhouette, body, jo, a);
    benchmark::DoNotOptimize(a);
  }
}

// The joint view, segmentation to arm lengths (skeleton, modified chain codes, corners).
void BM_JointViewPipeline(benchmark::State& state) {
  const Frames& f = frames(static_cast<int>(state.range(0)));
  SegmentationOptions so;
  SilhouetteOptions sil;
  JointOptions jo;
  const BackgroundModel model = BackgroundModel::fromPlate(f.plate, so);
  const SilhouetteResult front = silhouetteOfFrame(model, f.tpose, so, sil);
  const ViewAnalysis front_analysis = analyseTPose(*front.silhouette, jo);
  for (auto _ : state) {
    const SilhouetteResult s = silhouetteOfFrame(model, f.joint, so, sil);
    BodyParameters body;
    benchmark::DoNotOptimize(analyseJointView(*s.silhouette, &front_analysis.joints, jo, body));
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(1280)->Arg(1920)->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_MemcpyFloor)->Apply(sizes);
BENCHMARK(BM_Segmentation)
    ->ArgsProduct({{1280, 1920}, {1, 3}, {0, 1}})
    ->ArgNames({"width", "prefilter", "in_region"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlateKernel)
    ->ArgsProduct({{1280, 1920}, {0, 1, 2}})
    ->ArgNames({"width", "kernel"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mog2)->Apply(sizes);
BENCHMARK(BM_Silhouette)->Apply(sizes);
BENCHMARK(BM_LightDrift)->Apply(sizes);
BENCHMARK(BM_ChamferSkeleton)->Apply(sizes);
BENCHMARK(BM_CvDistanceTransformFullFrame)->Apply(sizes);
BENCHMARK(BM_FrontViewPipeline)->Apply(sizes);
BENCHMARK(BM_JointViewPipeline)->Apply(sizes);

}  // namespace

// As in the programs: freed frames stay in the process (see common/sys/memory.hpp).
int main(int argc, char** argv) {
  bodybooth::sys::retainFreedMemory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
