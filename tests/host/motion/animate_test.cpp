// Animation: the angle file's reader, posing the model through the H-Anim hierarchy checked
// against the twist-exponential arm chains (§2.3), and the animated VRML read back by an
// independent reader.
#include "host/motion/animate.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "host/motion/arm_chain.hpp"

namespace bodybooth::motion {
namespace {

namespace fs = std::filesystem;

// An angle file in the temporary directory for one test, removed after it.
class AngleFile {
 public:
  explicit AngleFile(const std::string& text)
      : path_(fs::temp_directory_path() /
              ("bodybooth-angles-" + std::to_string(::getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv")) {
    std::ofstream(path_) << text;
  }
  AngleFile(const AngleFile&) = delete;
  AngleFile& operator=(const AngleFile&) = delete;
  ~AngleFile() { fs::remove(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string error(const std::string& text) {
  try {
    readAngles(AngleFile(text).path());
  } catch (const AnimateError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(AngleFileTest, ReadsTrackedAndLost) {
  const auto frames = readAngles(AngleFile("frame,arm,joint,angle_deg,state\n"
                                           "f0,left,shoulder,-60.5,tracked\n"
                                           "f0,left,elbow,,lost\n"
                                           "f0,right,wrist,nan,tracked\n"
                                           "f1,right,elbow,12,tracked\n")
                                     .path());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(*frames[0].deg[0][0], -60.5);
  EXPECT_FALSE(frames[0].deg[0][1]);
  EXPECT_FALSE(frames[0].deg[1][2]);  // NaN is not an angle
  EXPECT_DOUBLE_EQ(*frames[1].deg[1][1], 12);
  EXPECT_FALSE(frames[1].deg[0][0]);  // missing is lost
}

TEST(AngleFileTest, MalformedFilesNameTheLine) {
  EXPECT_NE(error("frame,arm\n").find("line 1: expected the header"), std::string::npos);
  const std::string h = "frame,arm,joint,angle_deg,state\n";
  EXPECT_NE(error(h + "f0,middle,elbow,1,tracked\n").find("line 2: arm \"middle\""),
            std::string::npos);
  EXPECT_NE(error(h + "f0,left,knee,1,tracked\n").find("line 2: joint \"knee\""),
            std::string::npos);
  EXPECT_NE(error(h + "f0,left,elbow,abc,tracked\n").find("line 2: angle \"abc\""),
            std::string::npos);
  EXPECT_NE(error(h + "f0,left,elbow,1\n").find("expected 5 fields"), std::string::npos);
  EXPECT_NE(error(h).find("no angles"), std::string::npos);
  EXPECT_THROW(readAngles("/nonexistent/angles.csv"), AnimateError);
}

// A body whose arms are the chains' rest poses, one one-vertex "mesh" per segment at the
// segment's far joint, posed through the joint hierarchy, must land where the product of
// twist exponentials puts those joints.
TEST(PoseTest, JointHierarchyAgreesWithTheTwistChains) {
  recon::Body body;
  body.frame.col(0) = Eigen::Vector3d::UnitX();   // subject's left
  body.frame.col(1) = Eigen::Vector3d::UnitZ();   // up
  body.frame.col(2) = -Eigen::Vector3d::UnitY();  // forwards
  body.joints["HumanoidRoot"] = {0, 0, 0.9};
  const ArmChain left(ArmSide::Left, {0.18, 0, 1.4}, 0.25, 0.26, 0.19);
  const ArmChain right(ArmSide::Right, {-0.18, 0, 1.4}, 0.25, 0.26, 0.19);
  std::vector<exporter::Mesh> meshes;
  for (const auto& [p, chain] : {std::pair{"l_", &left}, std::pair{"r_", &right}}) {
    const ArmJoints& j = chain->rest();
    body.joints[std::string(p) + "shoulder"] = j.shoulder;
    body.joints[std::string(p) + "elbow"] = j.elbow;
    body.joints[std::string(p) + "wrist"] = j.wrist;
    for (const auto& [seg, joint, end] :
         {std::tuple{"upperarm", "shoulder", j.elbow}, std::tuple{"forearm", "elbow", j.wrist},
          std::tuple{"hand", "wrist", j.hand}}) {
      exporter::Mesh m;
      m.segment = std::string(p) + seg;
      m.joint = std::string(p) + joint;
      m.vertices = {body.frame.transpose() * (end - Eigen::Vector3d(0, 0, 0))};
      meshes.push_back(m);
    }
  }
  exporter::HumanoidFrame frame;
  frame.r = body.frame;
  frame.origin = Eigen::Vector3d::Zero();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> deg(-80, 80);
  for (int trial = 0; trial < 50; ++trial) {
    AngleFrame a;
    for (auto& arm : a.deg)
      for (auto& j : arm)
        j = deg(rng);
    const auto posed = poseMeshes(meshes, body, frame, jointRotations(a));
    for (int arm = 0; arm < 2; ++arm) {
      const ArmChain& chain = arm == 0 ? left : right;
      const double k = std::numbers::pi / 180;
      const ArmJoints expected = chain.pose({k * *a.deg[static_cast<size_t>(arm)][0],
                                             k * *a.deg[static_cast<size_t>(arm)][1],
                                             k * *a.deg[static_cast<size_t>(arm)][2]});
      const Eigen::Vector3d got[3] = {
          frame.toWorld(posed[static_cast<size_t>(3 * arm)].vertices[0]),
          frame.toWorld(posed[static_cast<size_t>(3 * arm + 1)].vertices[0]),
          frame.toWorld(posed[static_cast<size_t>(3 * arm + 2)].vertices[0])};
      EXPECT_LT((got[0] - expected.elbow).norm(), 1e-9);
      EXPECT_LT((got[1] - expected.wrist).norm(), 1e-9);
      EXPECT_LT((got[2] - expected.hand).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace bodybooth::motion
