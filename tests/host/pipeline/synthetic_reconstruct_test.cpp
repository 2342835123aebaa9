// Reconstruction of people the product has never seen: seeded random bodies in the synthetic
// booth, rendered, processed by the appliance pipeline and reconstructed with the booth's
// exact cameras, checked against the bodies' own dimensions. Their trunks are elliptic
// cylinders, so the girths are checked with the elliptic cross-section (n = 2): this tests
// the slice geometry, not the choice of section model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <tuple>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/pipeline/reconstruct_scan.hpp"
#include "tests/support/reference_shapes.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::pipeline {
namespace {

namespace fs = std::filesystem;

class SyntheticReconstructTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(SyntheticReconstructTest, LengthsGirthsAndJointsOfAnUnseenPerson) {
  const unsigned seed = GetParam();
  const synth::BodyShape shape = synth::randomShape(seed);
  const fs::path root =
      fs::temp_directory_path() /
      ("bodybooth-synth-recon-" + std::to_string(::getpid()) + "-" + std::to_string(seed));
  fs::remove_all(root);
  const cv::Size size(1280, 960);
  const auto renders = synth::writeCapture(shape, root / "capture", size, seed);
  std::vector<scan::StepError> errors;
  const scan::Manifest m =
      processCapture(loadCapture(root / "capture", errors), root / "scan", {}, errors);
  ASSERT_TRUE(m.ok());
  const std::map<std::string, camera::Camera> cameras = {
      {"front", testing::toCamera(synth::frontCamera(size), "front")},
      {"side", testing::toCamera(synth::sideCamera(size), "side")}};
  ReconstructOptions options;
  options.recon.section.torso_exponent = 2.0;
  const ScanReport r = reconstructScan(root / "scan", cameras, options);
  ASSERT_TRUE(r.ok) << r.error;

  const auto truth = synth::joints3d(shape, synth::Pose::TPose);
  const auto& got = r.measurements;
  std::printf("seed %u (stature %.2f m):", seed, shape.stature);
  double worst_length = 0;
  auto length = [&](const std::string& name, const std::string& a, const std::string& b) {
    const double t = 1000 * (truth.at(a) - truth.at(b)).norm();
    const double e = got.lengths_mm.at(name) - t;
    std::printf(" %s %+.1f", name.c_str(), e);
    worst_length = std::max(worst_length, std::abs(e));
  };
  for (const std::string s : {"l", "r"}) {
    length(s + "_upper_arm", s + "_shoulder", s + "_elbow");
    length(s + "_lower_arm", s + "_elbow", s + "_wrist");
    length(s + "_hand", s + "_wrist", s + "_fingertip");
  }
  length("arm_span", "l_fingertip", "r_fingertip");
  const double girth =
      1000 * testing::ellipsePerimeter(0.95 * shape.shoulder_half_width, shape.torso_half_depth);
  const double chest = got.girths.at("chest").value_mm - girth;
  const double waist = got.girths.at("waist").value_mm - girth;
  std::printf(" chest %+.1f waist %+.1f", chest, waist);
  std::vector<double> joint_errors;
  for (const char* j : {"l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
                        "l_fingertip", "r_fingertip", "head_top"})
    joint_errors.push_back(1000 * (got.joints_m.at(j) - truth.at(j)).norm());
  std::nth_element(joint_errors.begin(), joint_errors.begin() + 4, joint_errors.end());
  std::printf(" joints median %.1f mm, IoU %.3f/%.3f\n", joint_errors[4], r.iou_front, r.iou_side);
  // The appliance's 2D joints are within 6 px (≈ 20 mm here) of the truth; these lengths
  // are only as good as they are. The check below isolates the host's own error.
  EXPECT_LT(worst_length, 20.0);
  EXPECT_LT(std::abs(chest), 20.0);
  EXPECT_LT(std::abs(waist), 20.0);
  EXPECT_LT(joint_errors[4], 15.0);
  EXPECT_GE(r.iou_front, 0.95);
  EXPECT_GE(r.iou_side, 0.95);

  // Texture: the torso's and forearms' textures carry the colours the front camera sees
  // there (shirt and skin, as lit), not the curtain's.
  const cv::Mat front_image = cv::imread((root / "capture/images/tpose_front.jpg").string());
  const auto& fj = renders.at("front").joints;
  auto boxMean = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const cv::Rect box(cv::Point(static_cast<int>(std::min(a.x(), b.x())),
                                 static_cast<int>(std::min(a.y(), b.y()))),
                       cv::Point(static_cast<int>(std::max(a.x(), b.x())),
                                 static_cast<int>(std::max(a.y(), b.y()))));
    return cv::mean(front_image(box));
  };
  const Eigen::Vector2d chest_a =
      0.5 * (fj.at("r_shoulder") + fj.at("skullbase")) + Eigen::Vector2d(0, 40);
  const Eigen::Vector2d chest_b =
      0.5 * (fj.at("l_shoulder") + fj.at("skullbase")) + Eigen::Vector2d(0, 120);
  for (const auto& [segment, expected] :
       {std::pair{std::string("l5"), boxMean(chest_a, chest_b)},
        std::pair{
            std::string("l_forearm"),
            boxMean(0.7 * fj.at("l_elbow") + 0.3 * fj.at("l_wrist") - Eigen::Vector2d(0, 3),
                    0.3 * fj.at("l_elbow") + 0.7 * fj.at("l_wrist") + Eigen::Vector2d(0, 3))}}) {
    const cv::Mat tex = cv::imread((root / "scan" / ("texture_" + segment + ".png")).string());
    ASSERT_FALSE(tex.empty()) << segment;
    // The whole patch: the unseen back takes the colours seen around it.
    const cv::Scalar got_front = cv::mean(tex);
    double worst = 0;
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(got_front[c] - expected[c]));
    std::printf("  texture %s: mean BGR %.0f %.0f %.0f, front image there %.0f %.0f %.0f\n",
                segment.c_str(), got_front[0], got_front[1], got_front[2], expected[0], expected[1],
                expected[2]);
    EXPECT_LT(worst, 20.0) << segment;
  }

  // The same scan with the exact 2D arm joints: what is left is the host's own error.
  scan::Manifest exact = scan::readManifest(root / "scan");
  for (const auto& [view, name] :
       {std::pair{scan::ViewId::Front, "front"}, std::pair{scan::ViewId::ArmsSide, "arms_side"}}) {
    for (auto& [joint, p] : exact.views.at(view).joints) {
      if (renders.at(name).joints.contains(joint) && joint != "head_top" && joint != "skullbase")
        p = renders.at(name).joints.at(joint);
    }
  }
  scan::writeManifest(root / "scan", exact);
  const ScanReport e = reconstructScan(root / "scan", cameras, options);
  ASSERT_TRUE(e.ok) << e.error;
  double worst_exact = 0;
  for (const std::string s : {"l", "r"}) {
    for (const auto& [name, a, b] : {std::tuple{"_upper_arm", "_shoulder", "_elbow"},
                                     std::tuple{"_lower_arm", "_elbow", "_wrist"},
                                     std::tuple{"_hand", "_wrist", "_fingertip"}}) {
      const double t = 1000 * (truth.at(s + a) - truth.at(s + b)).norm();
      worst_exact = std::max(worst_exact, std::abs(e.measurements.lengths_mm.at(s + name) - t));
    }
  }
  std::printf("  with exact 2D arm joints: worst length error %.1f mm\n", worst_exact);
  EXPECT_LT(worst_exact, 1.0);
  if (!HasFailure())
    fs::remove_all(root);
  else
    std::printf("  capture and scan kept in %s\n", root.string().c_str());
}

INSTANTIATE_TEST_SUITE_P(Seeds, SyntheticReconstructTest, ::testing::Range(1u, 7u));

// Legs standing together (or a skirt) show no gap between them: the appliance cuts at the
// hips from the body's height and says so, and the host reconstructs the scan.
TEST(SyntheticLegsTogetherTest, NoLegGapIsCutAtTheHipsAndReconstructed) {
  synth::BodyShape shape = synth::randomShape(3);
  shape.feet_apart = false;
  const fs::path root =
      fs::temp_directory_path() / ("bodybooth-synth-legs-" + std::to_string(::getpid()));
  fs::remove_all(root);
  const cv::Size size(1280, 960);
  synth::writeCapture(shape, root / "capture", size, 3);
  std::vector<scan::StepError> errors;
  const scan::Manifest m =
      processCapture(loadCapture(root / "capture", errors), root / "scan", {}, errors);
  for (const auto& e : m.errors)
    ADD_FAILURE() << e.step << ": " << e.reason;
  ASSERT_TRUE(m.ok());
  const scan::View& front = m.views.at(scan::ViewId::Front);
  EXPECT_NE(std::find(front.quality.begin(), front.quality.end(), "no_leg_gap"),
            front.quality.end());
  ASSERT_TRUE(front.cut_row);
  // Between the tops of the legs and the bottom of the waist's band (0.56 × stature).
  const synth::PinholeCamera camera = synth::frontCamera(size);
  const double legs_top =
      camera.project({0, 0, shape.hip_height - 0.06 * shape.stature / 1.72}).y();
  const double waist_band = camera.project({0, 0, 0.56 * shape.stature}).y();
  std::printf("cut row %.0f, legs from row %.0f, waist band from row %.0f\n", *front.cut_row,
              legs_top, waist_band);
  EXPECT_LT(*front.cut_row, legs_top);
  EXPECT_GT(*front.cut_row, waist_band);

  const std::map<std::string, camera::Camera> cameras = {
      {"front", testing::toCamera(camera, "front")},
      {"side", testing::toCamera(synth::sideCamera(size), "side")}};
  ReconstructOptions options;
  options.recon.section.torso_exponent = 2.0;
  options.textured = false;
  options.previews = false;
  const ScanReport r = reconstructScan(root / "scan", cameras, options);
  ASSERT_TRUE(r.ok) << r.error;
  const double girth =
      1000 * testing::ellipsePerimeter(0.95 * shape.shoulder_half_width, shape.torso_half_depth);
  EXPECT_LT(std::abs(r.measurements.girths.at("chest").value_mm - girth), 20.0);
  EXPECT_LT(std::abs(r.measurements.girths.at("waist").value_mm - girth), 20.0);
  if (!HasFailure())
    fs::remove_all(root);
}

}  // namespace
}  // namespace bodybooth::pipeline
