// Slice reconstruction on analytic bodies seen by the booth's two cameras: silhouettes are
// ray-cast exactly, so every error is the method's. Torso slices are checked against the
// true cross-sections of an ellipsoid and an elliptic cylinder, the epipolar
// correspondences against the fundamental matrix, arm slices against a tapered arm, leg
// slices against two legs of stacked elliptic cylinders.
#include "host/recon/slices.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "host/calib/epipolar.hpp"
#include "host/recon/measure.hpp"
#include "tests/support/reference_shapes.hpp"

namespace bodybooth::recon {
namespace {

using camera::Camera;

Camera boothCamera(const std::string& name, const Vec3& centre, const Vec3& forward) {
  Camera c;
  c.name = name;
  c.width = 1280;
  c.height = 960;
  c.k << 995.5556, 0, 639.5, 0, 995.5556, 479.5, 0, 0, 1;
  const Vec3 z = forward.normalized();
  const Vec3 y = Vec3(0, 0, -1);
  const Vec3 x = y.cross(z);
  c.r.row(0) = x;
  c.r.row(1) = y;
  c.r.row(2) = z;
  c.t = -c.r * centre;
  return c;
}
const Camera kFront = boothCamera("front", {0, -3.3, 1.3}, {0, 1, 0});
const Camera kSide = boothCamera("side", {-3.1, 0, 1.3}, {1, 0, 0});

// An axis-aligned ellipsoid (or, with `cylinder`, an elliptic cylinder clipped to
// |z − centre.z| ≤ radii.z).
struct Solid {
  Vec3 centre;
  Vec3 radii;
  bool cylinder = false;
  bool hit(const Camera::Ray& r) const {
    Vec3 o = (r.origin - centre).cwiseQuotient(radii);
    Vec3 d = r.direction.cwiseQuotient(radii);
    if (cylinder) {
      // Solve in x, y only, then clip to the caps.
      const double a = d.head<2>().squaredNorm(), b = 2 * o.head<2>().dot(d.head<2>()),
                   c = o.head<2>().squaredNorm() - 1;
      const double disc = b * b - 4 * a * c;
      if (disc < 0)
        return false;
      const double t0 = (-b - std::sqrt(disc)) / (2 * a), t1 = (-b + std::sqrt(disc)) / (2 * a);
      double s0 = (-1 - o.z()) / d.z(), s1 = (1 - o.z()) / d.z();
      if (s0 > s1)
        std::swap(s0, s1);
      return std::max(t0, s0) <= std::min(t1, s1);
    }
    const double a = d.squaredNorm(), b = 2 * o.dot(d), c = o.squaredNorm() - 1;
    return b * b - 4 * a * c >= 0;
  }
};

cv::Mat render(const Camera& cam, const std::vector<Solid>& solids) {
  cv::Mat mask(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Camera::Ray r = cam.ray({x, y});
      for (const Solid& s : solids) {
        if (s.hit(r)) {
          mask.at<uint8_t>(y, x) = 255;
          break;
        }
      }
    }
  }
  return mask;
}

struct Torso {
  Solid solid;
  cv::Mat front, side;
  HorizontalSlicing slicing() const {
    HorizontalSlicing h;
    h.front = &kFront;
    h.side = &kSide;
    h.front_mask = &front;
    h.side_mask = &side;
    const Vec3 c = solid.centre;
    h.first_row = std::ceil(kFront.project(c + Vec3(0, 0, 0.8 * solid.radii.z())).y());
    h.last_row = std::floor(kFront.project(c - Vec3(0, 0, 0.8 * solid.radii.z())).y());
    h.centre_column = kFront.project(c).x();
    h.axis_point = c;
    return h;
  }
};

Torso makeTorso(const Solid& s) {
  return {s, render(kFront, {s}), render(kSide, {s})};
}

SectionOptions ellipse() {
  SectionOptions o;
  o.model = SectionModel::Superellipse;
  o.points_per_ring = 96;
  return o;
}

TEST(HorizontalSlicesTest, EllipticCylinderGirthAndTangentCorners) {
  // Off the booth's axis, so that perspective and the epipolar slant matter.
  const Torso t = makeTorso({{0.06, 0.05, 1.15}, {0.16, 0.12, 0.3}, true});
  const auto slices = sliceHorizontally(t.slicing(), ellipse(), 2.0, "torso");
  ASSERT_GT(slices.size(), 100u);
  const Eigen::Matrix3d f = calib::fundamentalMatrix(kFront.projection(), kSide.projection());
  for (const Slice& s : slices) {
    // Every corner is seen on a silhouette edge by both cameras, and the two pixels are
    // epipolar correspondences.
    for (const Vec3& c : s.corners) {
      EXPECT_LT(calib::epipolarDistance(f, kFront.project(c), kSide.project(c)), 1e-6);
      const Vec3 local = (c - t.solid.centre).cwiseQuotient(t.solid.radii);
      // Corners of the tangent quadrilateral lie outside the ellipse, but not far.
      const double r = local.head<2>().norm();
      EXPECT_GT(r, 1.0);
      EXPECT_LT(r, 1.6);
    }
  }
  for (double h : {0.95, 1.1, 1.3}) {
    const auto g = girthAt(slices, h);
    ASSERT_TRUE(g) << h;
    EXPECT_NEAR(*g / testing::ellipsePerimeter(0.16, 0.12), 1.0, 0.01) << "at z = " << h;
  }
}

TEST(HorizontalSlicesTest, BothCorrespondenceRulesOnASmoothBody) {
  // A head-sized ellipsoid high in the image and off the axes, where the epipolar lines
  // slant most (thesis Fig. 6.8). On a smooth convex body the plain silhouette crossing is
  // itself a visual-hull point; the correction function assumes vertical side tangents.
  const Torso t = makeTorso({{0.08, 0.06, 1.62}, {0.08, 0.10, 0.12}, false});
  HorizontalSlicing with = t.slicing();
  HorizontalSlicing without = with;
  without.correction = false;
  const auto a = sliceHorizontally(with, ellipse(), 2.0, "head");
  const auto b = sliceHorizontally(without, ellipse(), 2.0, "head");
  double err_with = 0, err_without = 0;
  int n = 0;
  for (double h = 1.54; h <= 1.70; h += 0.02, ++n) {
    const double k = std::sqrt(1 - std::pow((h - 1.62) / 0.12, 2));
    const double truth = testing::ellipsePerimeter(0.08 * k, 0.10 * k);
    const auto ga = girthAt(a, h), gb = girthAt(b, h);
    ASSERT_TRUE(ga && gb) << h;
    err_with += std::abs(*ga - truth) / truth;
    err_without += std::abs(*gb - truth) / truth;
  }
  std::printf("ellipsoid girth: mean error %.2f %% with the correction, %.2f %% without\n",
              100 * err_with / n, 100 * err_without / n);
  EXPECT_LT(err_with / n, 0.02);
  EXPECT_LT(err_without / n, 0.02);
}

TEST(HorizontalSlicesTest, CorrectionFunctionUnderAnOverhangingHead) {
  // A neck under a wider head (the situation of Fig. 6.8): the correction takes the side
  // column of the near, visible corner for the far one. In this booth the epipolar lines
  // slant by only ~2 px across a neck, so both rules stay accurate; the correction must be
  // no worse.
  const Solid neck{{0.05, 0.05, 1.47}, {0.05, 0.05, 0.08}, true};
  const Solid head{{0.05, 0.03, 1.66}, {0.09, 0.11, 0.13}, false};
  Torso t{neck, render(kFront, {neck, head}), render(kSide, {neck, head})};
  HorizontalSlicing with = t.slicing();
  with.first_row = std::ceil(kFront.project({0.05, 0.05, 1.53}).y());
  with.last_row = std::floor(kFront.project({0.05, 0.05, 1.42}).y());
  HorizontalSlicing without = with;
  without.correction = false;
  const auto a = sliceHorizontally(with, ellipse(), 2.0, "neck");
  const auto b = sliceHorizontally(without, ellipse(), 2.0, "neck");
  double worst_with = 0, worst_without = 0;
  for (double h = 1.43; h <= 1.52; h += 0.01) {
    const auto ga = girthAt(a, h), gb = girthAt(b, h);
    ASSERT_TRUE(ga && gb) << h;
    worst_with = std::max(worst_with, std::abs(*ga / (2 * std::numbers::pi * 0.05) - 1));
    worst_without = std::max(worst_without, std::abs(*gb / (2 * std::numbers::pi * 0.05) - 1));
  }
  std::printf("neck girth: worst error %.1f %% with the correction, %.1f %% without\n",
              100 * worst_with, 100 * worst_without);
  EXPECT_LT(worst_with, 0.03);
  EXPECT_LT(worst_without, 0.03);
  EXPECT_LE(worst_with, worst_without + 0.005);
}

TEST(HorizontalSlicesTest, EmptySilhouetteIsAClearError) {
  Torso t = makeTorso({{0.0, 0.0, 1.15}, {0.16, 0.12, 0.3}, true});
  t.side.setTo(0);
  try {
    sliceHorizontally(t.slicing(), ellipse(), 2.0, "torso");
    FAIL() << "accepted an empty side view";
  } catch (const SliceError& e) {
    EXPECT_NE(std::string(e.what()).find("torso: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not cross the side silhouette"), std::string::npos)
        << e.what();
  }
}

TEST(VerticalSlicesTest, TaperedArmOnTheMidPlane) {
  // A left arm along +X: an ellipsoid 0.3 m long, 45 mm high and 55 mm deep at its middle;
  // in the arms-side view it has turned 90° about its axis (height and depth swap) and the
  // subject has stepped 4 cm to the left, which the fingertip alignment must absorb.
  const Solid arm{{0.5, 0.0, 1.35}, {0.3, 0.055, 0.045}};
  Solid turned{{0.54, 0.0, 1.35}, {0.3, 0.045, 0.055}};
  const cv::Mat front = render(kFront, {arm});
  const cv::Mat side = render(kFront, {turned});
  VerticalSlicing v;
  v.camera = &kFront;
  v.front_mask = &front;
  v.side_mask = &side;
  v.front_root = kFront.project(arm.centre - Vec3(0.3, 0, 0));
  v.front_tip = kFront.project(arm.centre + Vec3(0.3, 0, 0));
  v.side_root = kFront.project(turned.centre - Vec3(0.3, 0, 0));
  v.side_tip = kFront.project(turned.centre + Vec3(0.3, 0, 0));
  v.first_column = kFront.project(arm.centre - Vec3(0.2, 0, 0)).x();
  v.last_column = kFront.project(arm.centre + Vec3(0.2, 0, 0)).x();
  v.mid_plane = geom::Plane::fromPointNormal(arm.centre, Vec3(0, -1, 0));
  const auto slices = sliceVertically(v, ellipse(), 2.0, "l_upperarm");
  ASSERT_GT(slices.size(), 50u);
  for (const Slice& s : slices) {
    const double x = 0.25 * (s.corners[0] + s.corners[1] + s.corners[2] + s.corners[3]).x();
    const double k = std::sqrt(std::max(0.0, 1 - std::pow((x - 0.5) / 0.3, 2)));
    // Height from the front view, depth from the arms-side view.
    // Height between the top and bottom rays at the centre, depth between the offset planes.
    const double height = 0.5 * (s.corners[0] + s.corners[1] - s.corners[2] - s.corners[3]).z();
    const double depth = (s.corners[1] - s.corners[0]).y();
    EXPECT_NEAR(height, 2 * 0.045 * k, 0.004) << "x = " << x;
    EXPECT_NEAR(depth, 2 * 0.055 * k, 0.004) << "x = " << x;
  }
}

// Two legs, each a thigh and a calf of elliptic cylinders meeting at the knee (z = 0.45),
// the right leg nearer the side camera. The side camera sees the legs one behind the other
// and, through perspective, at different heights: its rows just below the knees show the
// nearer leg's calf beside the farther leg's thigh. Each leg's cut must
// still read its own section, in metres at its own distance.
TEST(LegSlicesTest, TwoLegsOfStackedCylindersReadTheirOwnSections) {
  struct Leg {
    Solid thigh, calf;
  };
  auto leg = [](double x) {
    return Leg{{{x, 0.01, 0.64}, {0.072, 0.080, 0.19}, true},
               {{x, 0.01, 0.25}, {0.050, 0.058, 0.20}, true}};
  };
  const Leg left = leg(0.11), right = leg(-0.11);
  const std::vector<Solid> solids = {left.thigh, left.calf, right.thigh, right.calf};
  const cv::Mat front = render(kFront, solids);
  const cv::Mat side = render(kSide, solids);
  auto axis = [](const Leg& l) {
    return std::vector<Vec3>{l.thigh.centre + Vec3(0, 0, 0.16),
                             {l.thigh.centre.x(), 0.01, 0.45},
                             l.calf.centre - Vec3(0, 0, 0.15)};
  };
  for (const bool is_left : {true, false}) {
    const Leg& l = is_left ? left : right;
    LegSlicing in;
    in.front = &kFront;
    in.side = &kSide;
    in.front_mask = &front;
    in.side_mask = &side;
    in.axis = axis(l);
    in.other_axis = axis(is_left ? right : left);
    in.top_z = 0.80;
    in.bottom_z = 0.08;
    in.step_m = 0.004;
    const auto slices = sliceLeg(in, ellipse(), 2.0, is_left ? "left leg" : "right leg");
    ASSERT_GT(slices.size(), 150u);
    for (const Slice& s : slices) {
      for (const Vec3& c : s.corners)
        EXPECT_NEAR(c.z(), s.image_coord / 1000, 1e-12);  // horizontal cuts
    }
    // The thigh, the calf just below the knee (where the other leg's thigh shares the side
    // view's row), and the calf's middle.
    for (const auto& [h, a, b] : {std::tuple{0.70, 0.072, 0.080}, std::tuple{0.43, 0.050, 0.058},
                                  std::tuple{0.25, 0.050, 0.058}}) {
      const auto g = girthAt(slices, h);
      ASSERT_TRUE(g) << h;
      EXPECT_NEAR(*g / testing::ellipsePerimeter(a, b), 1.0, 0.015)
          << (is_left ? "left" : "right") << " leg at z = " << h;
    }
  }
}

TEST(LegSlicesTest, NoLegInTheFrontViewIsAClearError) {
  const cv::Mat empty(kFront.height, kFront.width, CV_8UC1, cv::Scalar(0));
  LegSlicing in;
  in.front = &kFront;
  in.side = &kSide;
  in.front_mask = &empty;
  in.side_mask = &empty;
  in.axis = {{0.1, 0, 0.8}, {0.1, 0, 0.1}};
  in.other_axis = {{-0.1, 0, 0.8}, {-0.1, 0, 0.1}};
  in.top_z = 0.8;
  in.bottom_z = 0.1;
  try {
    sliceLeg(in, ellipse(), 2.0, "left leg");
    FAIL() << "an empty view must not give a leg";
  } catch (const SliceError& e) {
    EXPECT_NE(std::string(e.what()).find("left leg: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("front silhouette has no leg"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bodybooth::recon
