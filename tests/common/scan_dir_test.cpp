#include "common/scan/scan_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

namespace bodybooth::scan {
namespace {
namespace fs = std::filesystem;

class ScanDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bodybooth-scan-dir-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ScanDirTest, ManifestAndMaskRoundTrip) {
  Manifest m;
  m.scan_id = newScanId();
  View v;
  v.camera = "front";
  v.size = {64, 48};
  v.mask = "front_mask.png";
  m.views[ViewId::Front] = v;
  cv::Mat mask = cv::Mat::zeros(48, 64, CV_8UC1);
  mask(cv::Rect(10, 10, 20, 30)).setTo(255);
  writePng(dir_ / v.mask, mask);
  writeManifest(dir_, m);
  const Manifest back = readManifest(dir_);
  EXPECT_EQ(back, m);
  const cv::Mat read = readMask(dir_, ViewId::Front, back.views.at(ViewId::Front));
  EXPECT_EQ(cv::countNonZero(read != mask), 0);
  EXPECT_FALSE(fs::exists(dir_ / "manifest.json.tmp"));
}

TEST_F(ScanDirTest, MaskChecksNameTheViewAndTheProblem) {
  View v;
  v.camera = "front";
  v.size = {64, 48};
  v.mask = "m.png";
  auto expectError = [&](const std::string& fragment) {
    try {
      readMask(dir_, ViewId::Joint, v);
      FAIL() << "accepted";
    } catch (const ScanFormatError& e) {
      EXPECT_NE(std::string(e.what()).find("joint view mask"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectError("m.png: cannot open (No such file or directory)");
  std::ofstream(dir_ / "m.png") << "this is not a PNG";
  expectError("m.png: not an image file");
  writePng(dir_ / "m.png", cv::Mat(48, 32, CV_8UC1, cv::Scalar(255)));
  expectError("but the manifest says 64x48");
  writePng(dir_ / "m.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
  expectError("neither 0 nor 255");
  writePng(dir_ / "m.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(255, 255, 255)));
  expectError("single-channel");
}

TEST_F(ScanDirTest, MissingManifestIsAClearError) {
  EXPECT_THROW(readManifest(dir_ / "nope"), ScanFormatError);
}

}  // namespace
}  // namespace bodybooth::scan
