#include "host/motion/arm_chain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

namespace bodybooth::motion {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 vec(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// Independent construction: each segment's direction in the frontal plane from its absolute
// elevation (mirrored for the right arm).
ArmJoints planar(ArmSide side, const Vec3& s, double upper, double lower, double hand,
                 double elevation, double flexion, double bend) {
  const double out = side == ArmSide::Left ? 1.0 : -1.0;
  auto dir = [&](double a) { return Vec3(out * std::cos(a), 0.0, std::sin(a)); };
  ArmJoints j;
  j.shoulder = s;
  j.elbow = s + upper * dir(elevation);
  j.wrist = j.elbow + lower * dir(elevation + flexion);
  j.hand = j.wrist + hand * dir(elevation + flexion - bend);
  return j;
}

TEST(ArmChainTest, ProductOfExponentialsMatchesThePlanarConstruction) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (ArmSide side : {ArmSide::Left, ArmSide::Right}) {
    const ArmChain chain(side, {0.18, 0.0, 1.35}, 0.25, 0.26, 0.19);
    for (int i = 0; i < 50; ++i) {
      const double a = angle(rng), b = angle(rng), c = angle(rng);
      const ArmJoints p = chain.pose({a, b, c});
      const ArmJoints q = planar(side, {0.18, 0.0, 1.35}, 0.25, 0.26, 0.19, a, b, c);
      EXPECT_LT((p.elbow - q.elbow).norm(), 1e-12);
      EXPECT_LT((p.wrist - q.wrist).norm(), 1e-12);
      EXPECT_LT((p.hand - q.hand).norm(), 1e-12);
    }
  }
}

TEST(ArmChainTest, FiveDofReducesToThreeAndKeepsSegmentLengths) {
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  const ArmChain chain(ArmSide::Right, {-0.18, 0.0, 1.35}, 0.25, 0.26, 0.19);
  for (int i = 0; i < 50; ++i) {
    const double a = angle(rng), b = angle(rng), c = angle(rng);
    const ArmJoints three = chain.pose({a, b, c});
    const ArmJoints five = chain.pose({0.0, a, 0.0, b, c});
    EXPECT_LT((three.hand - five.hand).norm(), 1e-12);
    const ArmJoints any = chain.pose({angle(rng), a, angle(rng), b, c});
    EXPECT_NEAR((any.elbow - any.shoulder).norm(), 0.25, 1e-12);
    EXPECT_NEAR((any.wrist - any.elbow).norm(), 0.26, 1e-12);
    EXPECT_NEAR((any.hand - any.wrist).norm(), 0.19, 1e-12);
  }
  // Forward/back alone swings the straight arm in the horizontal plane.
  const ArmJoints forward = chain.pose({0.5, 0.0, 0.0, 0.0, 0.0});
  EXPECT_NEAR(forward.hand.z(), 1.35, 1e-12);
  EXPECT_GT(std::abs(forward.hand.y()), 0.3);
  // The upper-arm twist alone moves nothing of a straight arm.
  EXPECT_LT((chain.pose({0.0, 0.0, 1.0, 0.0, 0.0}).hand - chain.rest().hand).norm(), 1e-12);
  EXPECT_THROW(chain.pose({1.0, 2.0}), std::invalid_argument);
}

TEST(ArmChainTest, JointTransformedShoulderMovesWithTheElevation) {
  const ArmChain chain(ArmSide::Left, {0.18, 0.0, 1.35}, 0.25, 0.26, 0.19);
  const Vec3 shift(-0.01, 0.0, 0.03);  // m per radian: in and up as the arm rises
  for (double elevation : {-1.2, -0.4, 0.0, 0.7}) {
    const ArmJoints plain = chain.pose({elevation, 0.3, 0.1});
    const ArmJoints moved = chain.pose({elevation, 0.3, 0.1}, shift);
    const Vec3 expected = elevation * shift;
    // The whole arm translates with the shoulder; nothing else changes.
    EXPECT_LT((moved.shoulder - plain.shoulder - expected).norm(), 1e-12);
    EXPECT_LT((moved.elbow - plain.elbow - expected).norm(), 1e-12);
    EXPECT_LT((moved.hand - plain.hand - expected).norm(), 1e-12);
  }
  // In the 5-DOF chain the elevation is the second angle.
  const ArmJoints five = chain.pose({0.2, 0.5, 0.0, 0.0, 0.0}, shift);
  EXPECT_LT((five.shoulder - chain.rest().shoulder - 0.5 * shift).norm(), 1e-12);
}

// The sample's tracking sequence: its rig's joints follow the chain posed with its own
// frontal-plane angles.
TEST(ArmChainTest, ReproducesTheSampleTrackingSequence) {
  std::ifstream in(std::string(BODYBOOTH_SAMPLE_DIR) + "/gt_tracking.json");
  if (!in)
    GTEST_SKIP() << "sample booth not found";
  const nlohmann::json g = nlohmann::json::parse(in);
  double worst = 0.0;
  for (const auto& [side, name] :
       {std::pair{ArmSide::Left, "left"}, std::pair{ArmSide::Right, "right"}}) {
    const auto& j0 = g["frames"][0]["joints_3d"];
    const std::string p = name;
    const Vec3 s = vec(j0[p + "_shoulder"]);
    const double upper = (vec(j0[p + "_elbow"]) - s).norm();
    const double lower = (vec(j0[p + "_wrist"]) - vec(j0[p + "_elbow"])).norm();
    const double hand = (vec(j0[p + "_hand_mcp3"]) - vec(j0[p + "_wrist"])).norm();
    const ArmChain chain(side, s, upper, lower, hand);
    for (const auto& f : g["frames"]) {
      const auto& a = f["frontal_plane_angles"][name];
      const ArmJoints posed = chain.pose({a["upperarm_elevation_deg"].get<double>() * kDeg,
                                          a["elbow_flexion_deg"].get<double>() * kDeg,
                                          a["wrist_bend_deg"].get<double>() * kDeg});
      for (const auto& [ours, theirs] :
           {std::pair{posed.elbow, p + "_elbow"}, std::pair{posed.wrist, p + "_wrist"},
            std::pair{posed.hand, p + "_hand_mcp3"}}) {
        const Vec3 t = vec(f["joints_3d"][theirs]);
        // Compare in the frontal plane, where the angles are defined.
        worst = std::max(worst, std::hypot(ours.x() - t.x(), ours.z() - t.z()));
      }
    }
  }
  std::printf("tracking sequence: worst joint %.2f mm from the rig\n", 1000.0 * worst);
  EXPECT_LT(worst, 0.002);
}

}  // namespace
}  // namespace bodybooth::motion
