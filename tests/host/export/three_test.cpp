// The sample's model.glb in a real client: three.js's GLTFLoader in headless Chromium
// (tests/clients/render_gltf.mjs), seen through the booth's front camera. Its silhouette
// must be the product's own front preview's, and an animation must move the arm.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/export/gltf.hpp"
#include "host/export/preview.hpp"
#include "tests/host/export/sample_body.hpp"

namespace bodybooth::exporter {
namespace {

namespace fs = std::filesystem;

// Renders `glb` at `times` as white on black through the front camera; the masks, in order.
std::vector<cv::Mat> renderInChromium(const testing::SampleBody& s, const fs::path& glb,
                                      const std::vector<double>& times) {
  const fs::path script = fs::path(BODYBOOTH_SOURCE_DIR) / "tests/clients/render_gltf.mjs";
  const fs::path prefix = glb.parent_path() / (glb.stem().string() + "_three");
  std::string cmd = "node '" + script.string() + "' --glb '" + glb.string() + "' --cameras '" +
                    s.cameras_file.string() + "' --camera front --silhouette --out '" +
                    prefix.string() + "'";
  for (double t : times)
    cmd += " --time " + std::to_string(t);
  std::printf("%s\n", cmd.c_str());
  std::fflush(stdout);
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << "three.js in Chromium failed (node, tests/clients/node_modules and chromium "
                     "come from .ci/install-deps)";
    return {};
  }
  std::vector<cv::Mat> masks;
  for (size_t i = 0; i < times.size(); ++i) {
    const cv::Mat png =
        cv::imread(prefix.string() + "_" + std::to_string(i) + ".png", cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(png.empty());
    masks.push_back(png > 127);
  }
  return masks;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

TEST(ThreeJsTest, TheModelSeenFromTheFrontCameraIsTheProductsOwnFrontPreview) {
  const testing::SampleBody& s = testing::sampleBody();
  const std::vector<cv::Mat> three = renderInChromium(s, s.scan_dir / "model.glb", {0.0});
  ASSERT_EQ(three.size(), 1u);
  const cv::Mat own = modelSilhouette(s.meshes, s.frame, s.cameras.at("front"));
  ASSERT_EQ(three[0].size(), own.size());
  const double overlap = iou(three[0], own);
  std::printf("three.js vs the product's front preview: IoU %.4f (%d vs %d pixels)\n", overlap,
              cv::countNonZero(three[0]), cv::countNonZero(own));
  EXPECT_GE(overlap, 0.95);
}

TEST(ThreeJsTest, AnAnimationSampledAtTwoTimesRaisesTheArm) {
  const testing::SampleBody& s = testing::sampleBody();
  GltfAnimation anim;
  anim.name = "raise";
  anim.times = {0.0, 1.0};
  for (double deg : {0.0, 90.0}) {
    anim.rotations["l_shoulder"].emplace_back(
        Eigen::AngleAxisd(deg * std::numbers::pi / 180, Vec3::UnitZ()));
  }
  const fs::path glb = s.scan_dir / "raise_three.glb";
  std::ofstream(glb, std::ios::binary) << writeGlb(s.skinned, {"raise", "", &anim, &s.frame});
  const std::vector<cv::Mat> frames = renderInChromium(s, glb, {0.0, 1.0});
  ASSERT_EQ(frames.size(), 2u);
  // The subject's left arm is on the image's right: at 1 s it points up, above the head.
  const cv::Rect rest = cv::boundingRect(frames[0]), raised = cv::boundingRect(frames[1]);
  std::printf("top of the silhouette: row %d at rest, row %d with the arm raised\n", rest.y,
              raised.y);
  EXPECT_LT(raised.y, rest.y - 100);
  EXPECT_LT(iou(frames[0], frames[1]), 0.9);
  const cv::Mat right_half = frames[1](cv::Rect(frames[1].cols / 2, 0, frames[1].cols / 2, rest.y));
  EXPECT_GT(cv::countNonZero(right_half), 500) << "the raised arm is on the subject's left";
}

}  // namespace
}  // namespace bodybooth::exporter
