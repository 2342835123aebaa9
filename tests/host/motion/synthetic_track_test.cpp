// Joint tracking of people the tests have never seen: each seed is a synthetic person
// (tests/support/synthetic_booth.hpp) scanned in the booth at full size, then filmed by the
// front camera at half size in random poses whose angles are known exactly: arms and a
// sideways lean of the head, all in a plane parallel to the image, so that the image angles
// are the pose's, and standing up to 4 cm to either side of the spot where they were
// scanned (with the scan's shoulders fixed in the image, a 3 cm step alone costs 5.8° RMS).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "appliance/pipeline/process_capture.hpp"
#include "host/motion/track.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::motion {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 24;

// A seeded random pose the arms can take without the hand reaching the head or the body:
// the forearm points at most 75° up.
synth::Pose randomPose(std::mt19937& rng) {
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  synth::Pose p;
  p.upper_elevation_deg = uniform(-60, 60);
  p.elbow_flexion_deg = uniform(0, std::min(60.0, 75.0 - p.upper_elevation_deg));
  p.wrist_bend_deg = uniform(-15, 30);
  p.palms_forward = true;
  p.head_tilt_deg = uniform(-20, 20);
  p.sideways_m = uniform(-0.04, 0.04);
  return p;
}

class SyntheticTrackTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(SyntheticTrackTest, AnglesOfAnUnseenPersonInRandomPoses) {
  const unsigned seed = GetParam();
  const synth::BodyShape shape = synth::randomShape(seed);
  const fs::path root =
      fs::temp_directory_path() /
      ("bodybooth-synth-track-" + std::to_string(::getpid()) + "-" + std::to_string(seed));
  fs::remove_all(root);
  synth::writeCapture(shape, root / "capture", {1280, 960}, seed);
  std::vector<scan::StepError> errors;
  const scan::Manifest scan = pipeline::processCapture(
      pipeline::loadCapture(root / "capture", errors), root / "scan", {}, errors);
  for (const scan::StepError& e : scan.errors)
    ADD_FAILURE() << e.step << ": " << e.reason;
  ASSERT_TRUE(scan.ok());

  const synth::PinholeCamera camera = synth::frontCamera({640, 480});
  const cv::Mat plate = synth::renderPlate(camera, seed * 11 + 1);
  std::mt19937 rng(seed);
  std::vector<synth::Pose> poses;
  fs::create_directories(root / "frames");
  for (int i = 0; i < kFrames; ++i) {
    poses.push_back(randomPose(rng));
    const synth::Rendered r = synth::render(shape, poses.back(), camera, plate, seed * 11 + 2 + i);
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.jpg", i);
    cv::imwrite((root / "frames" / name).string(), r.image, {cv::IMWRITE_JPEG_QUALITY, 95});
  }

  TrackRequest request;
  request.scan_dir = root / "scan";
  request.background = root / "capture/images/background_front.jpg";  // full size
  request.video = root / "frames";
  request.out_dir = root / "out";
  request.overlays = false;
  request.smooth = false;  // the poses are independent: nothing to smooth over
  const TrackResult result = track(request);
  ASSERT_EQ(result.frames.size(), poses.size());

  double sq[3] = {0, 0, 0};
  int readings[3] = {0, 0, 0};
  double head_sq = 0, worst_shift = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const double shift = synth::sidewaysShiftPx(camera, poses[i].sideways_m);
    const auto& legs = result.frames[i].legs_shift_px;
    EXPECT_TRUE(legs.has_value()) << "frame " << i << ": the legs' band was not measured";
    if (legs)
      worst_shift = std::max(worst_shift, std::abs(*legs - shift));
    const auto& tilt = result.frames[i].head_tilt_deg;
    EXPECT_TRUE(tilt.has_value()) << "frame " << i << ": no head";
    if (tilt)
      head_sq += std::pow(*tilt - poses[i].head_tilt_deg, 2);
    const double truth[3] = {poses[i].upper_elevation_deg, poses[i].elbow_flexion_deg,
                             poses[i].wrist_bend_deg};
    for (const vision::ArmTrack& arm : result.frames[i].arms) {
      for (size_t j = 0; j < 3; ++j) {
        // Every joint is in view: lost is a failure too.
        EXPECT_EQ(arm.joint(j).state, vision::JointState::Tracked)
            << "frame " << i << " " << vision::kJointNames[j] << ": " << arm.joint(j).reason;
        if (arm.joint(j).state != vision::JointState::Tracked)
          continue;
        const double e = arm.joint(j).angle_deg - truth[j];
        sq[j] += e * e;
        ++readings[j];
      }
    }
  }
  const double targets[3] = {5.0, 5.0, 8.0};
  std::printf("seed %u (stature %.2f m):", seed, shape.stature);
  for (size_t j = 0; j < 3; ++j) {
    const double rms = std::sqrt(sq[j] / std::max(readings[j], 1));
    std::printf(" %s RMS %.2f°", vision::kJointNames[j], rms);
    EXPECT_LT(rms, targets[j]) << vision::kJointNames[j];
  }
  const double head_rms = std::sqrt(head_sq / kFrames);
  std::printf(" head tilt RMS %.2f°, step worst %.2f px off\n", head_rms, worst_shift);
  EXPECT_LT(head_rms, 2.0);
  EXPECT_LT(worst_shift, 0.5);
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SyntheticTrackTest, ::testing::Values(1u, 2u, 3u, 4u, 5u, 6u));

}  // namespace
}  // namespace bodybooth::motion
