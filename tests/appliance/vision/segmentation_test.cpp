#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/plate_kernel.hpp"
#include "appliance/vision/silhouette.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tests/support/options_check.hpp"

namespace bodybooth::vision {
namespace {

// The thesis's formulas (§4.1) written out directly, as the reference.
void reference(const cv::Vec3b& f, const cv::Vec3b& e, double& alpha, double& cd) {
  const double ee = double(e[0]) * e[0] + double(e[1]) * e[1] + double(e[2]) * e[2];
  alpha = (double(f[0]) * e[0] + double(f[1]) * e[1] + double(f[2]) * e[2]) / ee;
  cd = std::sqrt(std::pow(f[0] - alpha * e[0], 2) + std::pow(f[1] - alpha * e[1], 2) +
                 std::pow(f[2] - alpha * e[2], 2));
}

TEST(SegmentationTest, DistortionsMatchTheThesisFormulas) {
  std::mt19937 rng(4);
  const cv::Vec3f booth(0.9f, 0.4f, 0.2f);
  for (int i = 0; i < 2000; ++i) {
    const cv::Vec3b f(rng() % 256, rng() % 256, rng() % 256);
    const cv::Vec3b e(1 + rng() % 255, 1 + rng() % 255, 1 + rng() % 255);
    double alpha = 0, cd = 0;
    reference(f, e, alpha, cd);
    const Distortion d = distortion(f, e, booth / cv::norm(booth));
    EXPECT_NEAR(d.alpha, alpha, 1e-4 * std::max(1.0, alpha));
    EXPECT_NEAR(d.cd, cd, 2e-2 + 1e-4 * cd);
    EXPECT_LE(d.cd_booth, d.cd + 1e-3f);
  }
}

TEST(SegmentationTest, KnownColours) {
  const cv::Vec3f blue(1, 0, 0);  // BGR
  // Same colour: α = 1, CD = 0. Half as bright: α = 0.5, CD = 0 (a grey shadow).
  EXPECT_NEAR(distortion({200, 80, 40}, {200, 80, 40}, blue).alpha, 1.f, 1e-6);
  EXPECT_NEAR(distortion({100, 40, 20}, {200, 80, 40}, blue).alpha, 0.5f, 1e-6);
  EXPECT_NEAR(distortion({100, 40, 20}, {200, 80, 40}, blue).cd, 0.f, 1e-3);
  // White on blue: large CD.
  EXPECT_GT(distortion({230, 230, 230}, {200, 80, 40}, blue).cd, 100.f);
  // A darker pixel shifted towards blue is a booth shadow: the shift is discounted...
  const Distortion shadow = distortion({110, 30, 10}, {150, 140, 140}, blue);
  EXPECT_GT(shadow.cd, 30.f);
  EXPECT_LT(shadow.cd_booth, 0.5f * shadow.cd);
  // ...but a darker pixel shifted towards red is not.
  const Distortion red = distortion({60, 70, 110}, {150, 140, 140}, blue);
  EXPECT_NEAR(red.cd_booth, red.cd, 1e-3);
}

TEST(SegmentationTest, PlateSegmentationFindsAPlantedSubject) {
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.f, 2.f);
  cv::Mat plate(120, 160, CV_8UC3);
  // A plain loop: cv::Mat::forEach runs in parallel, and one generator shared by its threads
  // is a data race (and a plate that differs from run to run).
  for (auto it = plate.begin<cv::Vec3b>(); it != plate.end<cv::Vec3b>(); ++it) {
    *it = cv::Vec3b(cv::saturate_cast<uint8_t>(180 + noise(rng)),
                    cv::saturate_cast<uint8_t>(70 + noise(rng)),
                    cv::saturate_cast<uint8_t>(35 + noise(rng)));
  }
  cv::Mat frame = plate.clone();
  frame(cv::Rect(40, 30, 50, 60)).setTo(cv::Vec3b(190, 200, 210));  // a white shirt
  frame(cv::Rect(100, 30, 20, 60)) *= 0.7;                          // a shadow
  SegmentationOptions o;
  o.check();
  const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
  cv::Mat mask;
  segment(model, frame, o, mask);
  const cv::Rect inner(42, 32, 46, 56);
  EXPECT_EQ(cv::countNonZero(mask(inner)), inner.area());
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(102, 32, 16, 56))), 0) << "shadow is subject";
  EXPECT_LT(cv::countNonZero(mask), 50 * 60 + 2 * (50 + 60) * 2);
}

TEST(SegmentationTest, StatisticalModelNormalisesByEachPixelsSpread) {
  std::mt19937 rng(3);
  // Left half of the booth is noisy (σ = 12), right half quiet (σ = 1).
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 12; ++k) {
    cv::Mat f(40, 80, CV_8UC3);
    for (int y = 0; y < 40; ++y) {
      for (int x = 0; x < 80; ++x) {
        std::normal_distribution<float> n(0.f, x < 40 ? 12.f : 1.f);
        f.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(160 + n(rng)),
                                          cv::saturate_cast<uint8_t>(80 + n(rng)),
                                          cv::saturate_cast<uint8_t>(60 + n(rng)));
      }
    }
    frames.push_back(f);
  }
  SegmentationOptions o;
  o.prefilter_px = 1;
  o.chroma_threshold = 5.f;  // in units of b_i
  const BackgroundModel model = BackgroundModel::fromFrames(frames, o);
  ASSERT_TRUE(model.statistical());
  // A colour change of ~14 DN: within the noise on the left, far outside it on the right.
  cv::Mat frame(40, 80, CV_8UC3, cv::Scalar(160, 90, 50));
  cv::Mat mask;
  segment(model, frame, o, mask);
  EXPECT_LT(cv::countNonZero(mask(cv::Rect(0, 0, 40, 40))), 40 * 40 / 10);
  EXPECT_GT(cv::countNonZero(mask(cv::Rect(40, 0, 40, 40))), 40 * 40 * 9 / 10);
  EXPECT_THROW(BackgroundModel::fromFrames({frames[0]}, o), std::invalid_argument);
}

TEST(SegmentationTest, RejectsBadInput) {
  SegmentationOptions o;
  const BackgroundModel model = BackgroundModel::fromPlate(cv::Mat(10, 10, CV_8UC3), o);
  cv::Mat mask;
  EXPECT_THROW(segment(model, cv::Mat(12, 10, CV_8UC3), o, mask), std::invalid_argument);
  EXPECT_THROW(segment(model, cv::Mat(10, 10, CV_8UC1), o, mask), std::invalid_argument);
  EXPECT_THROW(BackgroundModel::fromPlate(cv::Mat(), o), std::invalid_argument);
  o.prefilter_px = 2;
  EXPECT_THROW(o.check(), std::invalid_argument);
  o = {};
  o.contact_shadow_height = 0.6f;
  EXPECT_THROW(o.check(), std::invalid_argument);
  o = {};
  o.contact_shadow_margin = 0.f;
  EXPECT_THROW(o.check(), std::invalid_argument);
}

// A leg standing on a grey floor, rows 20…179, columns 50…89, in `colour`; the floor two
// rows under it and two columns beside its lowest rows darkened to 0.35 (the contact
// shadow, as wide as the refinement's band), and a dark edge of the same darkness on its
// right side higher up. Returns the refined mask.
cv::Mat refinedLeg(const cv::Vec3b& colour, const SegmentationOptions& o) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 2.f);
  cv::Mat plate(200, 140, CV_8UC3);
  for (auto it = plate.begin<cv::Vec3b>(); it != plate.end<cv::Vec3b>(); ++it) {
    const uint8_t v = cv::saturate_cast<uint8_t>(140 + noise(rng));
    *it = cv::Vec3b(v, v, v);
  }
  cv::Mat frame = plate.clone();
  frame(cv::Rect(50, 20, 40, 160)).setTo(colour);
  frame(cv::Rect(48, 180, 44, 2)) *= 0.35;  // under the foot
  frame(cv::Rect(90, 174, 2, 6)) *= 0.35;   // beside the heel
  frame(cv::Rect(90, 60, 2, 40)) *= 0.35;   // the leg's shaded edge, above the feet
  const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
  cv::Mat raw;
  segment(model, frame, o, raw);
  cv::Mat mask = cleanMask(raw, SilhouetteOptions{});
  refineBoundary(model, frame, o, mask);
  return mask;
}

TEST(SegmentationTest, TheContactShadowAtTheFeetIsFloor) {
  SegmentationOptions o;
  const cv::Mat mask = refinedLeg(cv::Vec3b(60, 90, 150), o);  // a brown shoe
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(50, 20, 40, 160))), 40 * 160);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(40, 180, 60, 2))), 0) << "under the foot";
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(90, 174, 4, 6))), 0) << "beside the heel";
  // Higher up, the same darkening is the subject's shaded edge and stays.
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(90, 60, 2, 40))), 2 * 40);
  // Without the test, the refinement keeps nearly all the shadow under the foot (88 px): the
  // linear mix alone reads it as more than half shoe.
  o.contact_shadow_height = 0.f;
  const cv::Mat kept = refinedLeg(cv::Vec3b(60, 90, 150), o);
  EXPECT_GT(cv::countNonZero(kept(cv::Rect(40, 180, 60, 2))), 80);
}

// An empty booth's blue curtain with 2 DN of sensor noise.
cv::Mat curtainPlate(cv::Size size, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 2.f);
  cv::Mat plate(size, CV_8UC3);
  for (auto it = plate.begin<cv::Vec3b>(); it != plate.end<cv::Vec3b>(); ++it) {
    *it = cv::Vec3b(cv::saturate_cast<uint8_t>(180 + noise(rng)),
                    cv::saturate_cast<uint8_t>(80 + noise(rng)),
                    cv::saturate_cast<uint8_t>(40 + noise(rng)));
  }
  return plate;
}

// A shape drawn `scale` times finer, sampled at each pixel's centre as the exact masks are.
cv::Mat centreSamples(const cv::Mat& fine, int scale) {
  cv::Mat truth = cv::Mat::zeros(fine.rows / scale, fine.cols / scale, CV_8UC1);
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x)
      truth.at<uint8_t>(y, x) = fine.at<uint8_t>(y * scale + scale / 2, x * scale + scale / 2);
  }
  return truth;
}

// A forearm held out sideways, lit from above, drawn at 8× and averaged down: where its
// surface turns away from the camera, its top rim is up to 60 % brighter than the sleeve
// inside and its underside as much darker, fading over one and a half pixels. Its edges climb a
// pixel over the 64 columns, so that they cross every sub-pixel position. `truth` receives
// the pixels whose centre the arm covers.
cv::Mat shadedArm(const cv::Mat& plate, const cv::Vec3f& sleeve, cv::Mat& truth) {
  constexpr int kScale = 8;
  const cv::Size fine_size(plate.cols * kScale, plate.rows * kScale);
  cv::Mat fine(fine_size, CV_32FC3);
  cv::Mat inside = cv::Mat::zeros(fine_size, CV_8UC1);
  for (int y = 0; y < fine_size.height; ++y) {
    for (int x = 0; x < fine_size.width; ++x) {
      const double u = (x + 0.5) / kScale;  // image coordinates of the fine sample
      const double v = (y + 0.5) / kScale;
      const double top = 20.3 + u / 64.0;
      const double bottom = top + 24.0;
      cv::Vec3f colour(plate.at<cv::Vec3b>(y / kScale, x / kScale));
      if (u >= 4 && v >= top && v < bottom) {
        const double rim = 0.6 * (std::exp(-(v - top) / 1.5) - std::exp(-(bottom - v) / 1.5));
        colour = sleeve * static_cast<float>(1.0 + rim);
        inside.at<uint8_t>(y, x) = 255;
      }
      fine.at<cv::Vec3f>(y, x) = colour;
    }
  }
  cv::Mat averaged;
  cv::resize(fine, averaged, plate.size(), 0, 0, cv::INTER_AREA);
  cv::Mat frame;
  averaged.convertTo(frame, CV_8UC3);
  truth = centreSamples(inside, kScale);
  return frame;
}

TEST(SegmentationTest, AShadedRimIsPlacedWhereTheArmEnds) {
  const cv::Mat plate = curtainPlate(cv::Size(140, 64), 8);
  cv::Mat truth;
  const cv::Mat frame = shadedArm(plate, cv::Vec3f(110, 130, 160), truth);
  // Started from the truth, the refinement decides every pixel a row either side of it.
  const cv::Rect top_rows(8, 16, 130, 10);     // the top edge runs from row 20.4 to 22.5
  const cv::Rect bottom_rows(8, 40, 130, 10);  // the bottom edge, 24 rows lower
  auto wrong = [&](const SegmentationOptions& o, const cv::Rect& rows) {
    const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
    cv::Mat mask = truth.clone();
    refineBoundary(model, frame, o, mask);
    return cv::countNonZero((mask != truth)(rows));
  };
  SegmentationOptions shaded;
  shaded.contact_shadow_height = 0.f;                                  // no feet here
  EXPECT_LE(wrong(shaded, top_rows) + wrong(shaded, bottom_rows), 2);  // 0 + 0
  // The plain linear mix reads the bright rim as more arm than it is: in 14 of the 130
  // columns the top edge is a row too high (and the bottom edge in 4).
  SegmentationOptions linear = shaded;
  linear.shade_allowance = 0.f;
  EXPECT_GE(wrong(linear, top_rows), 10);
}

TEST(SegmentationTest, RefinementOptionsOutOfRangeNameTheField) {
  auto refused = [](auto set, const char* field) {
    SegmentationOptions o;
    set(o);
    testing_support::expectRefusedNaming(o, field);
  };
  refused([](SegmentationOptions& o) { o.shade_allowance = -0.5f; }, "shade_allowance");
  refused([](SegmentationOptions& o) { o.shade_allowance = 101.f; }, "shade_allowance");
  refused([](SegmentationOptions& o) { o.refine_passes = -1; }, "refine_passes");
  refused([](SegmentationOptions& o) { o.refine_passes = 9; }, "refine_passes");
  refused([](SegmentationOptions& o) { o.gap_coverage = 1.f; }, "gap_coverage");
  refused([](SegmentationOptions& o) { o.gap_coverage = -0.1f; }, "gap_coverage");
  refused([](SegmentationOptions& o) { o.gap_contrast = 0.f; }, "gap_contrast");
}

// A hand seen palm on, drawn at 8× and averaged down as a camera's pixels average the light:
// four fingers 4.5 px wide with gaps of 1.5 px between them, free at their tips, on a palm.
// `truth` receives the pixels whose centre the hand covers.
cv::Mat spreadHand(const cv::Mat& plate, const cv::Vec3b& skin, cv::Mat& truth) {
  constexpr int kScale = 8;
  cv::Mat fine = cv::Mat::zeros(plate.rows * kScale, plate.cols * kScale, CV_8UC1);
  auto fill = [&](double x, double y, double w, double h) {
    cv::rectangle(fine,
                  cv::Rect(cv::Point(static_cast<int>(x * kScale), static_cast<int>(y * kScale)),
                           cv::Size(static_cast<int>(w * kScale), static_cast<int>(h * kScale))),
                  255, cv::FILLED);
  };
  fill(20, 50, 30, 30);  // palm
  for (int k = 0; k < 4; ++k)
    fill(20 + 6 * k + 0.3, 25.3, 4.5, 25);  // fingers, tips at row 25.3
  cv::Mat coverage;
  cv::resize(fine, coverage, plate.size(), 0, 0, cv::INTER_AREA);
  truth = centreSamples(fine, kScale);
  cv::Mat frame = plate.clone();
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const float c = coverage.at<uint8_t>(y, x) / 255.f;
      const cv::Vec3f mix = c * cv::Vec3f(skin) + (1.f - c) * cv::Vec3f(plate.at<cv::Vec3b>(y, x));
      frame.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(mix[0]), cv::saturate_cast<uint8_t>(mix[1]),
                    cv::saturate_cast<uint8_t>(mix[2]));
    }
  }
  return frame;
}

TEST(SegmentationTest, TheGapsBetweenSpreadFingersAreOpened) {
  const cv::Mat plate = curtainPlate(cv::Size(70, 100), 6);
  cv::Mat truth;
  const cv::Mat frame = spreadHand(plate, cv::Vec3b(150, 170, 210), truth);
  const SegmentationOptions o;
  const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
  cv::Mat raw;
  segment(model, frame, o, raw);
  cv::Mat mask = cleanMask(raw, SilhouetteOptions{});
  refineBoundary(model, frame, o, mask);
  keepLargestRegionFilled(mask);
  // The gaps: background between the fingers, above the palm.
  cv::Mat between = cv::Mat::zeros(truth.size(), CV_8UC1);
  between(cv::Rect(21, 27, 22, 23)).setTo(255);
  between &= (truth == 0);
  const int gap_px = cv::countNonZero(between);
  ASSERT_GT(gap_px, 50);
  // The prefilter and the closing have bridged them (69 of 69 px), and the band refinement
  // cannot reach inside: a gap is no boundary once it is bridged.
  EXPECT_GT(cv::countNonZero(mask & between), gap_px * 9 / 10);
  openGaps(model, frame, o, mask);
  keepLargestRegionFilled(mask);
  EXPECT_LE(cv::countNonZero(mask & between), gap_px / 20);  // 0 of 69
  // What was taken out is background: no more than a few of the hand's pixels went with it.
  EXPECT_LE(cv::countNonZero(truth & ~mask), 3);  // 0
  // Off, nothing changes.
  SegmentationOptions off;
  off.gap_coverage = 0.f;
  cv::Mat bridged = cleanMask(raw, SilhouetteOptions{});
  const cv::Mat before = bridged.clone();
  openGaps(model, frame, off, bridged);
  EXPECT_EQ(cv::countNonZero(bridged != before), 0);
}

TEST(SegmentationTest, AShoeAsDarkAsTheShadowIsKept) {
  // A black shoe is the floor's shadow line itself: the mix explains a shadow pixel as well
  // as a darkened floor does, so nothing of the shoe is taken for floor.
  const cv::Mat mask = refinedLeg(cv::Vec3b(25, 25, 25), SegmentationOptions{});
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(50, 20, 40, 160))), 40 * 160);
}

}  // namespace
}  // namespace bodybooth::vision

namespace bodybooth::vision {
namespace {

TEST(SegmentationTest, ABlackPlateIsDecidedByColourDistanceNotByNoise) {
  // A black part of the scene (a test pattern's black bar, a dark booth corner): sensor noise
  // of a few DN must not make it subject; a real change must.
  SegmentationOptions o;
  o.prefilter_px = 1;
  cv::Mat plate(8, 64, CV_8UC3, cv::Scalar(1, 0, 2));
  const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
  cv::Mat frame(8, 64, CV_8UC3, cv::Scalar(0, 2, 1));           // noise
  frame(cv::Rect(40, 0, 24, 8)).setTo(cv::Scalar(30, 30, 30));  // a change
  cv::Mat mask;
  segment(model, frame, o, mask);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 40, 8))), 0);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(40, 0, 24, 8))), 24 * 8);
}

// A plate and a frame of random colours; in the top half the frame is the plate with small
// changes, so both outcomes are common, and the rows are long enough for every kernel's steps
// and an odd tail. Rows 16–31 of the plate are shades of `booth` (a booth curtain), where the
// booth-shadow discount does not apply, and rows 0–7 are nearly black (the colour distance
// decides).
struct RandomScene {
  cv::Mat plate;
  cv::Mat frame;
};
RandomScene randomScene(unsigned seed, cv::Scalar darken, const cv::Vec3f& booth) {
  std::mt19937 rng(seed);
  RandomScene s{cv::Mat(64, 253, CV_8UC3), cv::Mat(64, 253, CV_8UC3)};
  cv::theRNG().state = seed;
  cv::randu(s.plate, 0, 256);
  cv::randu(s.frame, 0, 256);
  s.plate.rowRange(0, 8) *= 0.1;
  for (int y = 16; y < 32; ++y) {
    for (int x = 0; x < s.plate.cols; ++x) {
      const float shade = 60.f + static_cast<float>(rng() % 180);
      cv::Vec3b& e = s.plate.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        e[c] = cv::saturate_cast<uint8_t>(shade * booth[c] + static_cast<float>(rng() % 5));
    }
  }
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < s.plate.cols; ++x) {
      const cv::Vec3b e = s.plate.at<cv::Vec3b>(y, x);
      cv::Vec3b& f = s.frame.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        f[c] = cv::saturate_cast<uint8_t>(e[c] * darken[c] + rng() % 9);
    }
  }
  return s;
}

// Pixels where `mask` differs from the reference per-pixel classification (distortion()),
// leaving out those within float rounding of a threshold; and how many are subject.
struct Agreement {
  int disagreements = 0;
  int subjects = 0;
};
Agreement compareWithReference(const RandomScene& s, const cv::Mat& mask,
                               const SegmentationOptions& o, const cv::Vec3f& booth) {
  Agreement a;
  for (int y = 0; y < s.plate.rows; ++y) {
    for (int x = 0; x < s.plate.cols; ++x) {
      const cv::Vec3b fb = s.frame.at<cv::Vec3b>(y, x);
      const cv::Vec3b eb = s.plate.at<cv::Vec3b>(y, x);
      const Distortion d = distortion(fb, eb, booth);
      const float cd = o.booth_shadow ? d.cd_booth : d.cd;
      const bool near = std::abs(cd - o.chroma_threshold) < 0.05f ||
                        std::abs(d.alpha - o.alpha_low) < 1e-4f ||
                        std::abs(d.alpha - o.alpha_high) < 1e-4f;
      const cv::Vec3f e = eb;
      const cv::Vec3f f = fb;
      // A plate pixel darker than 20 DN: the colour distance alone decides.
      const bool expected =
          e.dot(e) < 400.f
              ? cv::norm(f - e) > static_cast<double>(o.chroma_threshold)
              : cd > o.chroma_threshold || d.alpha < o.alpha_low || d.alpha > o.alpha_high;
      a.subjects += expected;
      if (!near && expected != (mask.at<uint8_t>(y, x) != 0))
        ++a.disagreements;
    }
  }
  return a;
}

// segment() decides like the reference per-pixel classification except within float
// rounding of a threshold.
TEST(SegmentationTest, FastKernelAgreesWithPerPixelClassification) {
  const RandomScene s = randomScene(21, cv::Scalar(0.8, 0.8, 0.8), cv::Vec3f(0.8f, 0.5f, 0.3f));
  SegmentationOptions o;
  o.prefilter_px = 1;
  const BackgroundModel model = BackgroundModel::fromPlate(s.plate, o);
  cv::Mat mask;
  segment(model, s.frame, o, mask);
  const Agreement a = compareWithReference(s, mask, o, model.boothColour());
  EXPECT_EQ(a.disagreements, 0);
  EXPECT_GT(a.subjects, static_cast<int>(s.plate.total() / 4));
  EXPECT_LT(a.subjects, static_cast<int>(s.plate.total() * 3 / 4));
}

// Every kernel this CPU runs (the hand-vectorised ones and the portable loop), each on its
// own, with and without the booth-shadow discount, on scenes whose darkening moves colours
// towards the booth colour (so the discount is decided) or away from it.
TEST(SegmentationTest, EveryPlateKernelAgreesWithPerPixelClassification) {
  const cv::Vec3f booth = cv::normalize(cv::Vec3f(200.f, 90.f, 40.f));
  ASSERT_EQ(std::string(detail::plateKernels().back().name), "portable");
  for (const detail::NamedPlateKernel& k : detail::plateKernels()) {
    for (const cv::Scalar& darken : {cv::Scalar(0.8, 0.6, 0.5), cv::Scalar(0.5, 0.7, 0.9)}) {
      for (const bool shadow : {true, false}) {
        const RandomScene s = randomScene(7, darken, booth);
        SegmentationOptions o;
        o.booth_shadow = shadow;
        detail::PlateThresholds t;
        for (int c = 0; c < 3; ++c)
          t.booth[c] = booth[c];
        t.alpha_low = o.alpha_low;
        t.alpha_high = o.alpha_high;
        t.chroma2 = o.chroma_threshold * o.chroma_threshold;
        t.shadow = shadow;
        cv::Mat mask(s.plate.size(), CV_8UC1, cv::Scalar(7));
        for (int y = 0; y < s.plate.rows; ++y) {
          const int n = s.plate.cols - y % 5;  // rows of several lengths, so several tails
          const int done = k.kernel(s.frame.ptr<uint8_t>(y), s.plate.ptr<uint8_t>(y),
                                    mask.ptr<uint8_t>(y), n, t);
          ASSERT_GE(done, 0);
          ASSERT_LE(done, n);
          // The rest of the row is the portable kernel's (the last in the list).
          detail::plateKernels().back().kernel(s.frame.ptr<uint8_t>(y) + 3 * done,
                                               s.plate.ptr<uint8_t>(y) + 3 * done,
                                               mask.ptr<uint8_t>(y) + done, n - done, t);
          // A kernel writes no further than it was asked to.
          for (int x = n; x < s.plate.cols; ++x)
            ASSERT_EQ(mask.at<uint8_t>(y, x), 7) << k.name << " wrote past the row end";
          // The cut-off end of the row, so that the whole scene can be compared.
          detail::plateKernels().back().kernel(s.frame.ptr<uint8_t>(y) + 3 * n,
                                               s.plate.ptr<uint8_t>(y) + 3 * n,
                                               mask.ptr<uint8_t>(y) + n, s.plate.cols - n, t);
        }
        const Agreement a = compareWithReference(s, mask, o, booth);
        EXPECT_EQ(a.disagreements, 0)
            << k.name << (shadow ? " with" : " without") << " the booth-shadow discount";
      }
    }
  }
}

}  // namespace
}  // namespace bodybooth::vision

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {

TEST(SegmentationTest, SubjectRegionHoldsTheWholeSubjectAndNothingWhenEmpty) {
  const std::string dir = std::string(BODYBOOTH_SAMPLE_DIR) + "/";
  const cv::Mat plate = cv::imread(dir + "images/background_front.jpg");
  if (plate.empty())
    GTEST_SKIP() << "sample booth not found at " << dir;
  SegmentationOptions o;
  const BackgroundModel model = BackgroundModel::fromPlate(plate, o);
  for (const char* view : {"tpose_front", "joint_front", "armsside_front"}) {
    const cv::Mat frame = cv::imread(dir + "images/" + view + ".jpg");
    const cv::Mat truth = cv::imread(dir + "masks/" + view + ".png", cv::IMREAD_GRAYSCALE);
    const cv::Rect region = findSubjectRegion(model, frame, o);
    const cv::Rect subject = cv::boundingRect(truth);
    EXPECT_EQ(region & subject, subject) << view;
    // The region is the subject's box and its margin, not the frame.
    EXPECT_LT(region.area(), 2 * subject.area()) << view;
    // Segmenting only there loses nothing of the subject.
    cv::Mat whole, inside;
    segment(model, frame, o, whole);
    segment(model, frame, o, inside, region);
    EXPECT_EQ(cv::countNonZero(whole(region) != inside(region)), 0) << view;
    EXPECT_EQ(cv::countNonZero(inside) - cv::countNonZero(inside(region)), 0) << view;
  }
  EXPECT_TRUE(findSubjectRegion(model, plate, o).empty());
}

}  // namespace
}  // namespace bodybooth::vision
