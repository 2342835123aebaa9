// The bundled sample's captures as a real booth's imaging changes them: the light on the
// person's shots warmer, cooler, brighter or darker than on the empty-booth plates, the
// sensor's noise. Each is written as a capture directory
// and processed as the booth processes one; the silhouettes and joints are measured against
// the sample's exact ground truth (targets: IoU ≥ 0.97 per view, joints median ≤ 3 px and
// max ≤ 8 px), and the light's drift must be reported in the manifest as it was applied.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "appliance/pipeline/process_capture.hpp"
#include "tests/support/booth_truth.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;
using testing_support::kTruthMasks;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

struct Imaging {
  const char* name;
  cv::Vec3f gain_bgr;  // the shots' light over the plates'
  double noise_dn;     // sensor noise added to every image (σ, DN)
};

const Imaging kImaging[] = {
    {"WarmerLight", {0.95f, 1.f, 1.04f}, 0},  // red +4 %, blue −5 %
    {"CoolerLight", {1.05f, 1.f, 0.95f}, 0},  // blue +5 %, red −5 %
    {"GreenerLight", {1.f, 1.05f, 1.f}, 0},   // green +5 %
    {"BrighterShots", cv::Vec3f::all(1.06f), 0},
    {"DarkerShots", cv::Vec3f::all(0.94f), 0},
    {"SensorNoise", cv::Vec3f::all(1.f), 3},
    {"WarmerBrighterAndNoisy", {0.95f * 1.06f, 1.06f, 1.04f * 1.06f}, 3},
    // Not yet within the targets: 4:2:0 JPEG at quality 75 (IoU 0.956–0.970, joints max
    // 11.5 px: the subject's shadows on the curtain beside the hips and legs join it).
};

// Writes `image` as the capture's file `name`, with the gains and the noise.
void writeImage(const cv::Mat& image, const fs::path& dir, const std::string& name,
                const Imaging& imaging, const cv::Vec3f& gain, int seed) {
  cv::Mat out;
  cv::multiply(image, cv::Scalar(gain[0], gain[1], gain[2]), out);
  if (imaging.noise_dn > 0) {
    cv::Mat noise(out.size(), CV_32FC3);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, imaging.noise_dn);
    cv::Mat f;
    out.convertTo(f, CV_32FC3);
    f += noise;
    f.convertTo(out, CV_8UC3);
  }
  // A lossless file under the .jpg name the capture layout asks for: OpenCV decodes by
  // content, and a PNG holds the colour at full resolution, as the camera delivers it.
  std::vector<uint8_t> png;
  cv::imencode(".png", out, png);
  std::ofstream((dir / "images" / (name + ".jpg")).string(), std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
}

// The sample's capture written with `imaging` applied to the shots (the plates as they were).
fs::path writeCapture(const Imaging& imaging, int seed) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("bodybooth-imaging-" + std::string(imaging.name) + "-" + std::to_string(::getpid()));
  fs::create_directories(dir / "images");
  for (const char* plate : {"background_front", "background_side"}) {
    const cv::Mat image = cv::imread((kSample / "images" / (std::string(plate) + ".jpg")).string());
    writeImage(image, dir, plate, imaging, cv::Vec3f::all(1.f), seed++);
  }
  for (const auto& [view, name] : kTruthMasks) {
    const cv::Mat image = cv::imread((kSample / "images" / (std::string(name) + ".jpg")).string());
    writeImage(image, dir, name, imaging, imaging.gain_bgr, seed++);
  }
  return dir;
}

class ImagingTest : public ::testing::TestWithParam<Imaging> {};

TEST_P(ImagingTest, SilhouettesAndJointsHold) {
  const Imaging& imaging = GetParam();
  if (!fs::exists(kSample / "images" / "tpose_front.jpg"))
    GTEST_SKIP() << "sample booth not found at " << kSample;
  const fs::path dir = writeCapture(imaging, 1);
  std::vector<scan::StepError> errors;
  const CaptureImages images = loadCapture(dir, errors);
  const fs::path out = dir / "scan";
  const scan::Manifest m = processCapture(images, out, PipelineOptions{}, errors);
  for (const auto& e : m.errors)
    ADD_FAILURE() << e.step << ": " << e.reason;
  for (const auto& [view, name] : kTruthMasks) {
    const double iou = testing_support::viewIoU(kSample, out, m, view, name);
    const scan::View& record = m.views.at(view);
    ASSERT_TRUE(record.light_drift) << name;
    const Eigen::Vector3d& g = record.light_drift->gain_rgb;
    std::printf("%-16s %-9s IoU %.4f  light gain r %.3f g %.3f b %.3f (agreement %.2f)\n",
                imaging.name, std::string(scan::viewName(view)).c_str(), iou, g[0], g[1], g[2],
                record.light_drift->agreement);
    EXPECT_GE(iou, 0.97) << name;
    // The drift reported is the one applied, to within the JPEG's and the noise's error.
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(g[c], imaging.gain_bgr[2 - c], 0.01) << name << ", channel " << c;
  }
  const auto joint_errors = testing_support::jointErrors(kSample, m, false);
  const auto [median, max] = testing_support::medianAndMax(joint_errors);
  std::printf("%-16s joints median %.1f px, max %.1f px\n", imaging.name, median, max);
  EXPECT_LE(median, 3.0);
  EXPECT_LE(max, 8.0);
  if (HasFailure())
    std::printf("the capture and its scan are kept in %s\n", dir.c_str());
  else
    fs::remove_all(dir);
}

// A lamp gone between the plates and the shots (a third less light) is beyond what the
// booth takes out: every view says so, and what to do, rather than "cut off by the frame".
TEST(ImagingFailureTest, ALightChangedBeyondCompensationAsksForTheEmptyBoothAgain) {
  if (!fs::exists(kSample / "images" / "tpose_front.jpg"))
    GTEST_SKIP() << "sample booth not found at " << kSample;
  const fs::path dir = writeCapture({"LampGone", cv::Vec3f::all(0.66f), 0}, 1);
  std::vector<scan::StepError> errors;
  const scan::Manifest m = processCapture(loadCapture(dir, errors), dir / "scan", {}, errors);
  for (const auto& [view, name] : kTruthMasks) {
    const scan::View& record = m.views.at(view);
    ASSERT_TRUE(record.error) << name;
    EXPECT_NE(record.error->reason.find("the light changed since the empty-booth image"),
              std::string::npos)
        << record.error->reason;
    EXPECT_NE(record.error->reason.find("retake it"), std::string::npos) << record.error->reason;
    ASSERT_TRUE(record.light_drift) << name;
    EXPECT_NEAR(record.light_drift->gain_rgb[1], 0.66, 0.02) << name;
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(SampleBooth, ImagingTest, ::testing::ValuesIn(kImaging),
                         [](const ::testing::TestParamInfo<Imaging>& p) {
                           return std::string(p.param.name);
                         });

}  // namespace
}  // namespace bodybooth::pipeline
