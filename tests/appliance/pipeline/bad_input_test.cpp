// Bad captures: every failure names the view, the step and the reason; partial outputs are
// kept; nothing crashes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;
using scan::ViewId;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSample / "images" / "tpose_front.jpg")) {
      GTEST_SKIP() << "sample booth not found at " << kSample;
    }
    root_ = fs::temp_directory_path() /
            ("bodybooth-bad-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "capture" / "images");
    for (const auto& entry : fs::directory_iterator(kSample / "images")) {
      fs::copy_file(entry.path(), root_ / "capture" / "images" / entry.path().filename());
    }
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path image(const char* name) const { return root_ / "capture" / "images" / name; }

  scan::Manifest run() {
    std::vector<scan::StepError> errors;
    const CaptureImages images = loadCapture(root_ / "capture", errors);
    return processCapture(images, root_ / "scan", PipelineOptions{}, errors);
  }

  static bool hasError(const scan::Manifest& m, const std::string& step_fragment,
                       const std::string& reason_fragment) {
    for (const auto& e : m.errors) {
      if (e.step.find(step_fragment) != std::string::npos &&
          e.reason.find(reason_fragment) != std::string::npos) {
        return true;
      }
    }
    return false;
  }

  fs::path root_;
};

TEST_F(BadInputTest, MissingImageIsNamedAndOtherViewsGoOn) {
  fs::remove(image("tpose_side.jpg"));
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "side view: load", "missing image")) << scan::toJson(m);
  EXPECT_FALSE(m.views.at(ViewId::Front).error);
  EXPECT_TRUE(fs::exists(root_ / "scan" / "manifest.json"));
  EXPECT_TRUE(fs::exists(root_ / "scan" / "front_mask.png"));
}

TEST_F(BadInputTest, NonImageFileIsNamed) {
  std::ofstream(image("joint_front.jpg")) << "GIF89a? no, just text";
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "joint view: load", "joint_front.jpg: not an image file"))
      << scan::toJson(m);
  EXPECT_TRUE(hasError(m, "front view: arm joints", "joint view failed"));
}

// A file cut short by a transfer or a disk decodes to a grey-bottomed picture: it is named
// as the fault it is, not blamed on the person ("subject cut off by the frame").
TEST_F(BadInputTest, TruncatedImageIsNamedNotBlamedOnThePerson) {
  fs::resize_file(image("tpose_front.jpg"), 20000);
  const scan::Manifest m = run();
  EXPECT_TRUE(
      hasError(m, "front view: load", "tpose_front.jpg: damaged JPEG (Premature end of JPEG file)"))
      << scan::toJson(m);
  for (const auto& e : m.errors) {
    EXPECT_EQ(e.reason.find("cut off"), std::string::npos) << e.step << ": " << e.reason;
  }
  EXPECT_FALSE(m.views.at(ViewId::Side).error) << "the other views go on";
}

TEST_F(BadInputTest, PlateOfAnotherSize) {
  cv::Mat small = cv::imread(image("background_side.jpg").string());
  cv::resize(small, small, {640, 480});
  cv::imwrite(image("background_side.jpg").string(), small);
  const scan::Manifest m = run();
  EXPECT_TRUE(
      hasError(m, "side view: segmentation", "1280x960 but its background plate is 640x480"))
      << scan::toJson(m);
}

TEST_F(BadInputTest, EmptyBooth) {
  fs::copy_file(image("background_front.jpg"), image("tpose_front.jpg"),
                fs::copy_options::overwrite_existing);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "front view: segmentation", "empty booth")) << scan::toJson(m);
}

// Rows of the T-pose front view replaced by the empty booth's: clothing the colour of the
// curtain there.
void blendIntoTheCurtain(const fs::path& view, const fs::path& plate_file, int first_row,
                         int last_row) {
  cv::Mat img = cv::imread(view.string());
  const cv::Mat plate = cv::imread(plate_file.string());
  const cv::Rect band(0, first_row, img.cols, last_row - first_row + 1);
  plate(band).copyTo(img(band));
  cv::imwrite(view.string(), img);
}

TEST_F(BadInputTest, ShirtTheColourOfTheCurtainSplitsTheSubject) {
  // The subject spans rows 354–892; the shirt below the arms vanishes, leaving the head and
  // arms above and the two legs below.
  blendIntoTheCurtain(image("tpose_front.jpg"), image("background_front.jpg"), 500, 700);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "front view: segmentation", "the subject is in 3 pieces (rows 353–500"))
      << scan::toJson(m);
  EXPECT_TRUE(hasError(m, "front view: segmentation", "clothing the colour of the curtain"));
}

TEST_F(BadInputTest, TrousersTheColourOfTheCurtainLoseTheLegs) {
  blendIntoTheCurtain(image("tpose_front.jpg"), image("background_front.jpg"), 640, 959);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "front view: segmentation", "its legs are missing")) << scan::toJson(m);
}

TEST_F(BadInputTest, SubjectCutOffByTheFrame) {
  cv::Mat img = cv::imread(image("tpose_front.jpg").string());
  cv::Mat plate = cv::imread(image("background_front.jpg").string());
  const cv::Mat truth =
      cv::imread((kSample / "masks" / "tpose_front.png").string(), cv::IMREAD_GRAYSCALE);
  // Paste the subject 420 px to the left on the plate: the right hand leaves the frame.
  cv::Mat shifted = plate.clone();
  img(cv::Rect(420, 0, 860, 960))
      .copyTo(shifted(cv::Rect(0, 0, 860, 960)), truth(cv::Rect(420, 0, 860, 960)));
  cv::imwrite(image("tpose_front.jpg").string(), shifted);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "front view: segmentation", "cut off by the frame at the left edge"))
      << scan::toJson(m);
}

TEST_F(BadInputTest, ArmsDownHasNoArmpits) {
  // A person with the arms hanging down, painted on the plate: head, torso with the arms
  // against it, legs apart.
  cv::Mat img = cv::imread(image("background_front.jpg").string());
  const cv::Scalar shirt(225, 225, 230), skin(150, 170, 215), trousers(90, 120, 140);
  cv::ellipse(img, {640, 390}, {24, 32}, 0, 0, 360, skin, cv::FILLED);
  cv::rectangle(img, cv::Rect(628, 415, 24, 25), skin, cv::FILLED);
  cv::rectangle(img, cv::Rect(580, 440, 120, 190), shirt, cv::FILLED);
  cv::rectangle(img, cv::Rect(562, 445, 20, 210), skin, cv::FILLED);
  cv::rectangle(img, cv::Rect(698, 445, 20, 210), skin, cv::FILLED);
  cv::rectangle(img, cv::Rect(585, 630, 45, 230), trousers, cv::FILLED);
  cv::rectangle(img, cv::Rect(650, 630, 45, 230), trousers, cv::FILLED);
  cv::imwrite(image("tpose_front.jpg").string(), img);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "front view: armpits", "no armpit corner")) << scan::toJson(m);
}

TEST_F(BadInputTest, AStraightArmedJointViewFailsItsPoseCheck) {
  // A T-pose where the joint view should be: the arm skeletons are straight.
  fs::copy_file(image("tpose_front.jpg"), image("joint_front.jpg"),
                fs::copy_options::overwrite_existing);
  const scan::Manifest m = run();
  EXPECT_TRUE(hasError(m, "joint view: pose check", "not in the zig-zag")) << scan::toJson(m);
}

// Randomised corrupt captures: truncated, garbage and resized files in random places never
// crash the pipeline, and every failure is recorded with a step and a reason.
TEST_F(BadInputTest, RandomlyCorruptedCapturesFailCleanly) {
  std::mt19937 rng(99);
  const char* names[] = {"background_front.jpg", "background_side.jpg", "tpose_front.jpg",
                         "tpose_side.jpg",       "joint_front.jpg",     "armsside_front.jpg"};
  for (int trial = 0; trial < 6; ++trial) {
    const fs::path victim = image(names[rng() % 6]);
    switch (rng() % 3) {
      case 0:
        if (fs::exists(victim))
          fs::resize_file(victim, fs::file_size(victim) / 3);
        break;
      case 1: {
        std::ofstream out(victim, std::ios::binary | std::ios::trunc);
        for (int i = 0; i < 4096; ++i)
          out.put(static_cast<char>(rng()));
        break;
      }
      default:
        fs::remove(victim);
        break;
    }
    const scan::Manifest m = run();
    for (const auto& e : m.errors) {
      EXPECT_FALSE(e.step.empty());
      EXPECT_FALSE(e.reason.empty());
    }
    EXPECT_NO_THROW(scan::readManifest(root_ / "scan"));
  }
}

}  // namespace
}  // namespace bodybooth::pipeline
