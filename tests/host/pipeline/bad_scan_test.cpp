// Bad scans and camera files: each gives a report naming the step and the reason, writes no
// model, and never crashes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/pipeline/reconstruct_scan.hpp"
#include "tests/support/reference_shapes.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::pipeline {
namespace {

namespace fs = std::filesystem;

class BadScanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("bodybooth-bad-scan-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    const cv::Size size(1280, 960);
    synth::writeCapture(synth::randomShape(3), root_ / "capture", size, 3);
    std::vector<scan::StepError> errors;
    const scan::Manifest m =
        processCapture(loadCapture(root_ / "capture", errors), root_ / "good", {}, errors);
    ASSERT_TRUE(m.ok());
    cameras_ = {{"front", testing::toCamera(synth::frontCamera(size), "front")},
                {"side", testing::toCamera(synth::sideCamera(size), "side")}};
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A copy of the good scan, changed by `edit`, reconstructed; returns the report.
  static ScanReport broken(const std::string& name,
                           const std::function<void(const fs::path&, scan::Manifest&)>& edit,
                           std::map<std::string, camera::Camera> cameras = cameras_) {
    const fs::path dir = root_ / name;
    fs::remove_all(dir);
    fs::copy(root_ / "good", dir);
    scan::Manifest m = scan::readManifest(dir);
    edit(dir, m);
    scan::writeManifest(dir, m);
    ScanReport r = reconstructScan(dir, cameras, {});
    EXPECT_FALSE(r.ok) << name;
    EXPECT_FALSE(fs::exists(dir / "model.wrl")) << name;
    return r;
  }

  static inline fs::path root_;
  static inline std::map<std::string, camera::Camera> cameras_;
};

TEST_F(BadScanTest, TheGoodScanWorks) {
  const ScanReport r = reconstructScan(root_ / "good", cameras_, {});
  EXPECT_TRUE(r.ok) << r.error;
}

// A scan that another booth than its own delivered, or made with another calibration than
// the host's, is reconstructed and flagged, the flags among the measurements' notes.
TEST_F(BadScanTest, ProvenanceThatDoesNotAddUpIsFlagged) {
  const fs::path dir = root_ / "provenance";
  fs::remove_all(dir);
  fs::copy(root_ / "good", dir);
  scan::Manifest m = scan::readManifest(dir);
  m.appliance_id = "booth-1";
  m.calibration_id = "sha256:1111";
  scan::writeManifest(dir, m);
  ReconstructOptions options;
  options.booth_id = "booth-1";
  options.calibration_id = "sha256:1111";
  ScanReport r = reconstructScan(dir, cameras_, options);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.flags.empty());

  options.booth_id = "booth-2";
  options.calibration_id = "sha256:2222";
  r = reconstructScan(dir, cameras_, options);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.flags.size(), 2u);
  EXPECT_EQ(r.flags[0],
            "provenance: the scan says booth \"booth-1\" made it, but booth \"booth-2\" "
            "delivered it");
  EXPECT_NE(r.flags[1].find("made with calibration sha256:1111 but the host's cameras are "
                            "sha256:2222"),
            std::string::npos)
      << r.flags[1];
  std::ifstream in(dir / "measurements.json");
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(json.find("delivered it"), std::string::npos);

  m.calibration_id.clear();
  scan::writeManifest(dir, m);
  r = reconstructScan(dir, cameras_, options);
  ASSERT_EQ(r.flags.size(), 2u);
  EXPECT_NE(r.flags[1].find("does not name the calibration"), std::string::npos) << r.flags[1];
}

TEST_F(BadScanTest, WithoutColourImagesTheModelIsUntexturedAndSaysSo) {
  const fs::path dir = root_ / "private";
  fs::remove_all(dir);
  fs::copy(root_ / "good", dir);
  scan::Manifest m = scan::readManifest(dir);
  for (auto& [id, view] : m.views) {
    if (!view.colour.empty())
      fs::remove(dir / view.colour);
    view.colour.clear();
  }
  scan::writeManifest(dir, m);
  const ScanReport r = reconstructScan(dir, cameras_, {});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0], "untextured: the scan carries no colour images (privacy setting)");
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_FALSE(entry.path().filename().string().starts_with("texture_")) << entry.path();
  std::ifstream wrl(dir / "model.wrl");
  const std::string text((std::istreambuf_iterator<char>(wrl)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("ImageTexture"), std::string::npos);
  EXPECT_NE(text.find("untextured: the scan carries no colour images"), std::string::npos);
}

TEST_F(BadScanTest, MissingView) {
  const auto r = broken(
      "no-side", [](const fs::path&, scan::Manifest& m) { m.views.erase(scan::ViewId::Side); });
  EXPECT_EQ(r.error, "reading the scan: the manifest has no side view");
}

TEST_F(BadScanTest, ViewTheApplianceFailed) {
  const auto r = broken("failed-arms", [](const fs::path&, scan::Manifest& m) {
    m.views.at(scan::ViewId::ArmsSide).error = scan::StepError{"joints", "arms down"};
    m.errors.push_back({"arms_side view: joints", "arms down"});
  });
  EXPECT_NE(r.error.find("the appliance failed the arms_side view (joints: arms down)"),
            std::string::npos)
      << r.error;
}

TEST_F(BadScanTest, MissingJoint) {
  const auto r = broken("no-elbow", [](const fs::path&, scan::Manifest& m) {
    m.views.at(scan::ViewId::Front).joints.erase("l_elbow");
  });
  EXPECT_EQ(r.error, "front view: no joint \"l_elbow\"");
}

TEST_F(BadScanTest, CameraForAnotherImageSize) {
  auto cams = cameras_;
  cams.at("side").width = 640;
  cams.at("side").height = 480;
  const auto r = broken(
      "small-camera", [](const fs::path&, scan::Manifest&) {}, cams);
  EXPECT_EQ(r.error,
            "cameras: the side view is 1280×960 but the side camera was calibrated at 640×480");
}

TEST_F(BadScanTest, CameraFileWithoutTheSideCamera) {
  auto cams = cameras_;
  cams.erase("side");
  const auto r = broken(
      "one-camera", [](const fs::path&, scan::Manifest&) {}, cams);
  EXPECT_EQ(r.error, "cameras: the camera file has no \"side\" camera");
}

TEST_F(BadScanTest, EmptySideSilhouette) {
  const auto r = broken("empty-side", [](const fs::path& dir, scan::Manifest& m) {
    const auto& v = m.views.at(scan::ViewId::Side);
    scan::writePng(dir / v.mask, cv::Mat::zeros(v.size.height, v.size.width, CV_8UC1));
  });
  EXPECT_EQ(r.error.rfind("torso: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("side silhouette"), std::string::npos) << r.error;
}

TEST_F(BadScanTest, JointOutsideTheBody) {
  const auto r = broken("wild-shoulder", [](const fs::path&, scan::Manifest& m) {
    m.views.at(scan::ViewId::Front).joints.at("l_shoulder") = {1270, 10};
  });
  EXPECT_EQ(r.error.rfind("l_upperarm: ", 0), 0u) << r.error;
}

TEST_F(BadScanTest, NotAScanDirectory) {
  const ScanReport r = reconstructScan(root_ / "does-not-exist", cameras_, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind("reading the scan: ", 0), 0u) << r.error;
}

TEST_F(BadScanTest, AFailureRemovesAnEarlierModel) {
  const fs::path dir = root_ / "rerun";
  fs::remove_all(dir);
  fs::copy(root_ / "good", dir);
  ASSERT_TRUE(reconstructScan(dir, cameras_, {}).ok);
  ASSERT_TRUE(fs::exists(dir / "model.wrl"));
  scan::Manifest m = scan::readManifest(dir);
  m.views.at(scan::ViewId::Front).joints.erase("skullbase");
  scan::writeManifest(dir, m);
  EXPECT_FALSE(reconstructScan(dir, cameras_, {}).ok);
  EXPECT_FALSE(fs::exists(dir / "model.wrl"));
  EXPECT_FALSE(fs::exists(dir / "measurements.json"));
}

}  // namespace
}  // namespace bodybooth::pipeline
