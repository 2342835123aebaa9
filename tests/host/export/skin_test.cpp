// The skinned body of the bundled sample: its weights are what glTF asks for, and bending a
// knee or an elbow 90° neither tears the surface apart (the patches meeting at the joint
// stay together) nor lets it cave in.
#include "host/export/skin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "tests/host/export/sample_body.hpp"

namespace bodybooth::exporter {
namespace {

class SkinTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { sample_ = &testing::sampleBody(); }
  static const testing::SampleBody& sample() { return *sample_; }
  static inline const testing::SampleBody* sample_ = nullptr;

  static int jointIndex(const SkinnedMesh& m, const std::string& name) {
    for (size_t j = 0; j < m.joints.size(); ++j)
      if (m.joints[j].name == name)
        return static_cast<int>(j);
    return -1;
  }
};

TEST_F(SkinTest, EveryVertexHasAtMostFourJointsWhoseWeightsSumToOne) {
  const SkinnedMesh& m = sample().skinned;
  size_t vertices = 0;
  for (const Mesh& mesh : sample().meshes)
    vertices += mesh.vertices.size();
  ASSERT_EQ(m.vertices.size(), vertices);
  ASSERT_EQ(m.uv.size(), vertices);
  ASSERT_EQ(m.joints.size(), 16u);  // the LOA-1 joints of a whole body
  EXPECT_EQ(m.joints[0].name, "HumanoidRoot");
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    float sum = 0;
    for (size_t s = 0; s < 4; ++s) {
      ASSERT_GE(m.weight[v][s], 0.0f);
      ASSERT_LT(m.influence[v][s], m.joints.size());
      if (m.weight[v][s] > 0) {
        EXPECT_NE(m.influence[v][s], 0) << "HumanoidRoot bears no surface (vertex " << v << ")";
      }
      if (s > 0) {
        EXPECT_LE(m.weight[v][s], m.weight[v][s - 1]) << "vertex " << v;
      }
      sum += m.weight[v][s];
    }
    EXPECT_NEAR(sum, 1.0f, 1e-6f) << "vertex " << v;
  }
  for (const Vec2& uv : m.uv) {
    EXPECT_TRUE(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1);
  }
  // A power-of-two atlas (every GPU mipmaps it).
  EXPECT_EQ(m.atlas.cols & (m.atlas.cols - 1), 0);
  EXPECT_EQ(m.atlas.rows & (m.atlas.rows - 1), 0);
}

// Far from every joint a vertex follows its own segment's joint alone; across a joint the
// weights change gradually: no edge of the surface spans more than 40 % of a full change
// (the largest, 37 %, is on the pelvis's coarse back ring at the crotch, where both hips'
// bands meet).
TEST_F(SkinTest, WeightsAreTheSegmentsJointAwayFromJointsAndChangeGraduallyAcrossThem) {
  const SkinnedMesh& m = sample().skinned;
  auto full = [&](size_t v) {
    std::vector<double> w(m.joints.size(), 0.0);
    for (size_t s = 0; s < 4; ++s)
      w[m.influence[v][s]] += static_cast<double>(m.weight[v][s]);
    return w;
  };
  double worst = 0;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      const auto a = full(static_cast<size_t>(t[e])), b = full(static_cast<size_t>(t[(e + 1) % 3]));
      double d = 0;
      for (size_t j = 0; j < a.size(); ++j)
        d += std::abs(a[j] - b[j]);
      worst = std::max(worst, d / 2);
    }
  }
  EXPECT_LT(worst, 0.40);
  std::printf("largest weight change along an edge: %.3f\n", worst);
  // Mid-thigh and mid-forearm follow their own joint only.
  size_t offset = 0;
  for (const Mesh& mesh : sample().meshes) {
    if (mesh.segment == "l_thigh" || mesh.segment == "r_forearm") {
      const size_t mid = offset + static_cast<size_t>(mesh.rings / 2 * (mesh.ring_size + 1));
      EXPECT_EQ(m.joints[m.influence[mid][0]].name, mesh.joint);
      EXPECT_FLOAT_EQ(m.weight[mid][0], 1.0f) << mesh.segment;
    }
    offset += mesh.vertices.size();
  }
}

// Distance from p to the segment a–b.
double toSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

struct BendFigures {
  double widest_gap_growth_m = 0;  // how much further apart the two patches came
  double least_radius_kept = 1;    // posed / rest distance to the bone, near the joint
};

// Bends `joint` by 90° about `axis` and measures, between the patch above and the patch
// below it, the gap that opens and how far the surface caves in towards the bones.
BendFigures bend(const testing::SampleBody& s, const SkinnedMesh& m, const std::string& joint,
                 const std::string& upper, const std::string& lower, const std::string& above,
                 const std::string& below, const Vec3& axis) {
  const std::vector<Vec3> posed = poseSkinnedMesh(
      m, {{joint, Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, axis))}});
  std::map<std::string, std::pair<size_t, size_t>> range;
  size_t offset = 0;
  for (const Mesh& mesh : s.meshes) {
    range[mesh.segment] = {offset, offset + mesh.vertices.size()};
    offset += mesh.vertices.size();
  }
  auto centre = [&](const std::string& name) {
    for (const SkinJoint& j : m.joints)
      if (j.name == name)
        return j.centre;
    throw std::runtime_error("no joint " + name);
  };
  const Vec3 c = centre(joint), a = centre(above), b = centre(below);
  const Eigen::AngleAxisd turn(std::numbers::pi / 2, axis);
  const Vec3 b_posed = c + turn * (b - c);
  BendFigures f;
  // Where the patches meet (they share a ring at the joint): each lower-patch vertex within
  // 12 mm of the upper patch and its nearest upper-patch vertex, at rest and bent.
  const auto [u0, u1] = range.at(upper);
  const auto [l0, l1] = range.at(lower);
  for (size_t v = l0; v < l1; ++v) {
    if ((m.vertices[v] - c).norm() > 0.12)
      continue;
    double rest = 1e9, now = 1e9;
    for (size_t u = u0; u < u1; ++u) {
      rest = std::min(rest, (m.vertices[v] - m.vertices[u]).norm());
      now = std::min(now, (posed[v] - posed[u]).norm());
    }
    if (rest < 0.012)
      f.widest_gap_growth_m = std::max(f.widest_gap_growth_m, now - rest);
  }
  // Near the joint, every vertex of both patches stays away from the bent bone.
  for (const auto& [first, last] : {range.at(upper), range.at(lower)}) {
    for (size_t v = first; v < last; ++v) {
      if ((m.vertices[v] - c).norm() > 0.10)
        continue;
      const double rest = std::min(toSegment(m.vertices[v], a, c), toSegment(m.vertices[v], c, b));
      const double now = std::min(toSegment(posed[v], a, c), toSegment(posed[v], c, b_posed));
      if (rest > 0.02)
        f.least_radius_kept = std::min(f.least_radius_kept, now / rest);
    }
  }
  return f;
}

TEST_F(SkinTest, BendingAKneeOrAnElbow90DegreesNeitherTearsNorCollapses) {
  // The knee bends backwards about the subject's left (+x); the elbow forwards about +y
  // (the arm is horizontal in the T-pose).
  const SkinnedMesh& m = sample().skinned;
  const BendFigures knee =
      bend(sample(), m, "l_knee", "l_thigh", "l_calf", "l_hip", "l_ankle", Vec3::UnitX());
  const BendFigures elbow = bend(sample(), m, "r_elbow", "r_upperarm", "r_forearm", "r_shoulder",
                                 "r_wrist", Vec3::UnitY());
  std::printf("knee 90°: gap grew %.1f mm, %.0f %% of the radius kept\n",
              1000 * knee.widest_gap_growth_m, 100 * knee.least_radius_kept);
  std::printf("elbow 90°: gap grew %.1f mm, %.0f %% of the radius kept\n",
              1000 * elbow.widest_gap_growth_m, 100 * elbow.least_radius_kept);
  // The outside of the bend stretches a little (8 mm over that 12 mm strip); rigid segments
  // open 4–9 cm.
  EXPECT_LT(knee.widest_gap_growth_m, 0.010);
  EXPECT_LT(elbow.widest_gap_growth_m, 0.010);
  // At a 90° bend's middle, blending two rotations keeps cos 45° ≈ 71 % of the outside's
  // distance from the joint and half the inside's from the bones (the flesh in the fold is
  // squeezed, as a real knee's is); weights that jump, or a wrong centre, would go below.
  EXPECT_GT(knee.least_radius_kept, 0.45);
  EXPECT_GT(elbow.least_radius_kept, 0.45);

  // The same bends with rigid segments (every vertex on its own segment's joint) tear.
  SkinnedMesh rigid = m;
  size_t v = 0;
  for (const Mesh& mesh : sample().meshes) {
    for (size_t i = 0; i < mesh.vertices.size(); ++i, ++v) {
      rigid.influence[v] = {static_cast<uint8_t>(jointIndex(m, mesh.joint)), 0, 0, 0};
      rigid.weight[v] = {1, 0, 0, 0};
    }
  }
  const BendFigures rigid_knee =
      bend(sample(), rigid, "l_knee", "l_thigh", "l_calf", "l_hip", "l_ankle", Vec3::UnitX());
  const BendFigures rigid_elbow = bend(sample(), rigid, "r_elbow", "r_upperarm", "r_forearm",
                                       "r_shoulder", "r_wrist", Vec3::UnitY());
  std::printf("rigid segments: the knee's gap grew %.1f mm, the elbow's %.1f mm\n",
              1000 * rigid_knee.widest_gap_growth_m, 1000 * rigid_elbow.widest_gap_growth_m);
  EXPECT_GT(rigid_knee.widest_gap_growth_m, 0.030);
  EXPECT_GT(rigid_elbow.widest_gap_growth_m, 0.030);
}

// Where patches meet on a shared ring (knees, ankles, elbows, wrists, the neck), their
// vertices at one point have one normal and one set of weights: no crease in the shading, and
// nothing that could part them when the joint turns.
TEST_F(SkinTest, PatchesThatShareARingShareItsNormalsAndWeights) {
  const SkinnedMesh& m = sample().skinned;
  std::vector<std::string> segment;
  for (const Mesh& mesh : sample().meshes)
    segment.insert(segment.end(), mesh.vertices.size(), mesh.segment);
  std::map<std::array<double, 3>, std::vector<size_t>> at;
  for (size_t v = 0; v < m.vertices.size(); ++v)
    at[{m.vertices[v].x(), m.vertices[v].y(), m.vertices[v].z()}].push_back(v);
  std::set<std::pair<std::string, std::string>> joined;
  for (const auto& [p, same] : at) {
    for (size_t i = 1; i < same.size(); ++i) {
      const size_t a = same[0], b = same[i];
      if (segment[a] == segment[b])
        continue;  // a patch's own seam
      joined.insert(std::minmax(segment[a], segment[b]));
      EXPECT_LT((m.normals[a] - m.normals[b]).norm(), 1e-12);
      EXPECT_EQ(m.influence[a], m.influence[b]);
      EXPECT_EQ(m.weight[a], m.weight[b]);
    }
  }
  for (const auto& pair :
       std::vector<std::pair<std::string, std::string>>{{"l5", "skull"},
                                                        {"l_calf", "l_thigh"},
                                                        {"l_calf", "l_hindfoot"},
                                                        {"r_forearm", "r_upperarm"},
                                                        {"l_forearm", "l_hand"}})
    EXPECT_TRUE(joined.contains(pair)) << pair.first << " and " << pair.second << " share no ring";
}

TEST_F(SkinTest, AtRestTheSkinnedMeshIsTheModel) {
  const SkinnedMesh& m = sample().skinned;
  const std::vector<Vec3> posed = poseSkinnedMesh(m, {});
  for (size_t v = 0; v < m.vertices.size(); ++v)
    ASSERT_LT((posed[v] - m.vertices[v]).norm(), 1e-7);  // the float weights' rounding
}

TEST_F(SkinTest, UntexturedItHasNoUvsAndNoAtlas) {
  const SkinnedMesh m = buildSkinnedMesh(sample().body, sample().meshes, sample().frame, {});
  EXPECT_TRUE(m.uv.empty());
  EXPECT_TRUE(m.atlas.empty());
  EXPECT_EQ(m.vertices.size(), sample().skinned.vertices.size());
}

TEST_F(SkinTest, ATextureWithoutItsMeshIsRefused) {
  std::vector<SegmentTexture> textures = sample().textures;
  textures.push_back({"l_toes", textures.front().image});
  EXPECT_THROW(buildSkinnedMesh(sample().body, sample().meshes, sample().frame, textures),
               std::invalid_argument);
}

}  // namespace
}  // namespace bodybooth::exporter
