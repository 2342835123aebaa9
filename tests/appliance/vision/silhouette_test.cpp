#include "appliance/vision/silhouette.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace bodybooth::vision {
namespace {

// A stick figure: torso, two legs with a gap starting at row 140, a hole, and noise.
cv::Mat figure() {
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(80, 40, 40, 100), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(80, 140, 15, 80), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(105, 140, 15, 80), 255, cv::FILLED);
  m.at<uint8_t>(10, 10) = 255;                              // noise
  cv::rectangle(m, cv::Rect(95, 70, 6, 6), 0, cv::FILLED);  // hole
  return m;
}

TEST(SilhouetteTest, CleansFillsAndFindsTheLegGap) {
  SilhouetteOptions o;
  const SilhouetteResult r = extractSilhouette(cleanMask(figure(), o), o);
  ASSERT_FALSE(r.failure) << r.failure->reason;
  ASSERT_TRUE(r.silhouette);
  EXPECT_EQ(r.silhouette->mask.at<uint8_t>(10, 10), 0);
  EXPECT_EQ(r.silhouette->mask.at<uint8_t>(72, 97), 255);
  ASSERT_TRUE(r.silhouette->cut_row);
  EXPECT_EQ(*r.silhouette->cut_row, 140);
  EXPECT_EQ(r.silhouette->cut, Silhouette::Cut::kLegGap);
  EXPECT_EQ(r.silhouette->bbox, cv::Rect(80, 40, 40, 180));
}

// The figure's legs span columns 80…119 in rows 140…219: the middle is 99.5, the width 40.
TEST(RowBandTest, TheExtentOfTheRegionsThatCrossTheBand) {
  cv::Mat m = figure();
  const auto legs = rowBand(m, 180, 200);
  ASSERT_TRUE(legs);
  EXPECT_EQ(legs->top_row, 180);
  EXPECT_EQ(legs->bottom_row, 200);
  EXPECT_DOUBLE_EQ(legs->middle_x, 99.5);
  EXPECT_DOUBLE_EQ(legs->width, 40);

  // A leg whose outer edge moves out by (y − 180) / 10 px: 10 rows by 1, one by 2. The
  // middle moves half as far as the edge, averaged over the 21 rows.
  cv::Mat leaning = figure();
  for (int y = 180; y <= 200; ++y)
    cv::line(leaning, {119, y}, {119 + (y - 180) / 10, y}, 255);
  const auto lean = rowBand(leaning, 180, 200);
  ASSERT_TRUE(lean);
  EXPECT_NEAR(lean->width, 40 + 12 / 21.0, 1e-12);
  EXPECT_NEAR(lean->middle_x, 99.5 + 6 / 21.0, 1e-12);

  // A blob beside a leg that ends inside the band (a shadow on the wall, a fingertip) is not
  // the legs; one that crosses it is.
  cv::rectangle(m, cv::Rect(140, 170, 10, 20), 255, cv::FILLED);
  EXPECT_DOUBLE_EQ(rowBand(m, 180, 200)->width, 40);
  cv::rectangle(m, cv::Rect(140, 170, 10, 40), 255, cv::FILLED);
  EXPECT_DOUBLE_EQ(rowBand(m, 180, 200)->width, 70);

  // Cut off by the image's side, empty, or outside the image: no band.
  cv::Mat cut = figure();
  cv::rectangle(cut, cv::Rect(0, 150, 81, 60), 255, cv::FILLED);
  EXPECT_FALSE(rowBand(cut, 180, 200));
  EXPECT_FALSE(rowBand(figure(), 0, 20));
  EXPECT_FALSE(rowBand(figure(), 230, 250));
  EXPECT_FALSE(rowBand(figure(), 200, 180));
}

TEST(SilhouetteTest, FixedCutLineWins) {
  SilhouetteOptions o;
  o.fixed_cut_row = 150;
  const SilhouetteResult r = extractSilhouette(cleanMask(figure(), o), o);
  EXPECT_EQ(*r.silhouette->cut_row, 150);
  EXPECT_EQ(r.silhouette->cut, Silhouette::Cut::kConfig);
}

TEST(SilhouetteTest, AChangedSceneIsNoSubject) {
  // Most of the frame unlike the plate (a camera moved, the light changed, a test pattern):
  // not a person, whichever edges it touches.
  SilhouetteOptions o;
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(0, 0, 200, 180), 255, cv::FILLED);
  const SilhouetteResult r = extractSilhouette(cleanMask(m, o), o);
  ASSERT_TRUE(r.failure);
  EXPECT_EQ(r.failure->step, "segmentation");
  EXPECT_NE(r.failure->reason.find("no subject: 75 % of the image differs"), std::string::npos)
      << r.failure->reason;
  // Scattered changes all over the image (a moving test pattern) with a modest largest region.
  const SilhouetteResult scattered = extractSilhouette(cleanMask(figure(), o), o, 0.7);
  ASSERT_TRUE(scattered.failure);
  EXPECT_NE(scattered.failure->reason.find("no subject: 70 %"), std::string::npos)
      << scattered.failure->reason;
  EXPECT_FALSE(extractSilhouette(cleanMask(figure(), o), o, 0.2).failure);
  // A short region (a caption burnt into the frame) is no person either.
  cv::Mat caption = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(caption, cv::Rect(0, 0, 120, 20), 255, cv::FILLED);
  const SilhouetteResult text = extractSilhouette(cleanMask(caption, o), o);
  ASSERT_TRUE(text.failure);
  EXPECT_NE(text.failure->reason.find("no subject: the largest region unlike the background "
                                      "plate is 20 px tall, a person at least 60 px"),
            std::string::npos)
      << text.failure->reason;
  o.max_area_fraction = 0.005;
  EXPECT_THROW(o.check(), std::invalid_argument);
}

TEST(SilhouetteTest, EmptyBoothAndCutOffSubject) {
  SilhouetteOptions o;
  const SilhouetteResult empty =
      extractSilhouette(cleanMask(cv::Mat::zeros(240, 200, CV_8UC1), o), o);
  ASSERT_TRUE(empty.failure);
  EXPECT_NE(empty.failure->reason.find("empty booth"), std::string::npos);
  cv::Mat m = figure();
  cv::rectangle(m, cv::Rect(0, 60, 90, 10), 255, cv::FILLED);  // an arm out of the frame
  const SilhouetteResult cut = extractSilhouette(cleanMask(m, o), o);
  ASSERT_TRUE(cut.failure);
  EXPECT_NE(cut.failure->reason.find("cut off by the frame at the left edge"), std::string::npos);
}

TEST(SilhouetteTest, ANotchBesideTheLegGapIsNotTheGap) {
  // The gap between the legs is columns 95…104. Row 181 also opens the left leg's inner edge
  // from column 92, and row 180 has a pocket at column 92 alone: joined to the gap in row
  // 181 but not in its own row.
  cv::Mat m = figure();
  m(cv::Rect(92, 181, 3, 1)).setTo(0);
  m.at<uint8_t>(180, 92) = 0;
  const auto top = findLegGapTop(m, cv::Rect(80, 40, 40, 180));
  ASSERT_TRUE(top);
  EXPECT_EQ(*top, 140);
}

TEST(SilhouetteTest, LegsTogetherHaveNoGap) {
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(80, 40, 40, 180), 255, cv::FILLED);
  EXPECT_FALSE(findLegGapTop(m, cv::Rect(80, 40, 40, 180)).has_value());
  // The cut line then lies at cut_fraction_without_gap of the height above the lowest row.
  SilhouetteOptions o;
  o.cut_fraction_without_gap = 0.5;
  const SilhouetteResult r = extractSilhouette(m, o);
  ASSERT_FALSE(r.failure) << r.failure->reason;
  ASSERT_TRUE(r.silhouette->cut_row);
  EXPECT_EQ(*r.silhouette->cut_row, 219 - 90);  // rows 40…219: 179 px from top to bottom
  EXPECT_EQ(r.silhouette->cut, Silhouette::Cut::kStature);
  o.cut_fraction_without_gap = 0.8;
  EXPECT_THROW(o.check(), std::invalid_argument);
}

TEST(SilhouetteTest, NoLegGapAndFeetBelowTheFrameHasNoCutLine) {
  // Legs together, the feet below the frame: the body's height is unknown.
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(80, 40, 40, 200), 255, cv::FILLED);
  const SilhouetteResult r = extractSilhouette(m, SilhouetteOptions{});
  ASSERT_TRUE(r.failure);
  EXPECT_NE(r.failure->reason.find("the feet are below the frame"), std::string::npos)
      << r.failure->reason;
  EXPECT_FALSE(r.silhouette->cut_row);
  // With a leg gap the feet may leave the frame: the gap places the cut line.
  cv::rectangle(m, cv::Rect(95, 150, 10, 90), 0, cv::FILLED);
  const SilhouetteResult gap = extractSilhouette(m, SilhouetteOptions{});
  EXPECT_FALSE(gap.failure) << gap.failure->reason;
  EXPECT_EQ(gap.silhouette->cut_row, 150);
}

TEST(SilhouetteTest, NoLegGapAndWiderThanTallHasLostItsLegs) {
  // Arms out, no legs below the trunk: 250 px wide, 100 px tall.
  cv::Mat m = cv::Mat::zeros(240, 300, CV_8UC1);
  cv::rectangle(m, cv::Rect(130, 60, 40, 100), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(25, 60, 250, 15), 255, cv::FILLED);
  const SilhouetteResult r = extractSilhouette(m, SilhouetteOptions{});
  ASSERT_TRUE(r.failure);
  EXPECT_EQ(r.failure->step, "segmentation");
  EXPECT_NE(r.failure->reason.find("40 % as tall as wide: its legs are missing"), std::string::npos)
      << r.failure->reason;
  EXPECT_FALSE(r.silhouette->cut_row);
}

// Independent reference: the largest 8-connected component by pixel count, then every
// background pixel not 4-connected to the image border filled.
cv::Mat referenceClean(const cv::Mat& m) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (!best || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA))
      best = i;
  }
  cv::Mat out = cv::Mat::zeros(m.size(), CV_8UC1);
  if (!best)
    return out;
  out.setTo(255, labels == best);
  cv::Mat padded;
  cv::copyMakeBorder(out, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(padded, cv::Point(0, 0), 128, nullptr, 0, 0, 4);
  out.setTo(255, padded(cv::Rect(1, 1, m.cols, m.rows)) == 0);
  return out;
}

TEST(SilhouetteTest, CleanMaskMatchesComponentsAndFloodFillReference) {
  std::mt19937 rng(5);
  SilhouetteOptions o;
  o.open_px = 1;
  o.close_px = 1;
  for (int trial = 0; trial < 30; ++trial) {
    cv::Mat m = cv::Mat::zeros(80, 100, CV_8UC1);
    // A big blob with holes, and smaller blobs around it.
    cv::ellipse(m, {50, 40}, {30, 25}, rng() % 180, 0, 360, 255, cv::FILLED);
    for (int k = 0; k < 4; ++k) {
      cv::circle(m, {static_cast<int>(30 + rng() % 40), static_cast<int>(25 + rng() % 30)},
                 1 + rng() % 4, 0, cv::FILLED);
      cv::circle(m, {static_cast<int>(rng() % 100), static_cast<int>(rng() % 80)}, 1 + rng() % 5,
                 255, cv::FILLED);
    }
    const cv::Mat ours = cleanMask(m, o);
    const cv::Mat reference = referenceClean(m);
    ASSERT_EQ(cv::countNonZero(ours != reference), 0) << "trial " << trial;
  }
}

// The boundary refinement decides pixel by pixel, so single pixels come off the silhouette or
// stay holes in it; keepLargestRegionFilled takes them out again, as the reference does.
TEST(SilhouetteTest, KeepLargestRegionFilledMatchesTheReference) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    cv::Mat m = figure();
    for (int k = 0; k < 20; ++k) {
      const cv::Point p(static_cast<int>(70 + rng() % 60), static_cast<int>(30 + rng() % 200));
      m.at<uint8_t>(p) = m.at<uint8_t>(p) ? 0 : 255;  // a pinhole inside, a speck outside
    }
    const cv::Mat reference = referenceClean(m);
    keepLargestRegionFilled(m);
    ASSERT_EQ(cv::countNonZero(m != reference), 0) << "trial " << trial;
  }
  // The gap between the legs is open to the bottom: it stays.
  cv::Mat legs = figure();
  legs.at<uint8_t>(10, 10) = 0;
  cv::rectangle(legs, cv::Rect(95, 70, 6, 6), 255, cv::FILLED);
  const cv::Mat before = legs.clone();
  keepLargestRegionFilled(legs);
  EXPECT_EQ(cv::countNonZero(legs != before), 0);
  cv::Mat empty = cv::Mat::zeros(20, 20, CV_8UC1);
  keepLargestRegionFilled(empty);
  EXPECT_EQ(cv::countNonZero(empty), 0);
}

}  // namespace
}  // namespace bodybooth::vision
