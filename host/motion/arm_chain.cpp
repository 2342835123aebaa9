#include "host/motion/arm_chain.hpp"

#include <stdexcept>

namespace bodybooth::motion {
namespace {

double outwards(ArmSide side) {
  return side == ArmSide::Left ? 1.0 : -1.0;
}

}  // namespace

ArmChain::ArmChain(ArmSide side, const Vec3& shoulder, double upper, double lower, double hand)
    : side_(side) {
  const Vec3 out(outwards(side), 0.0, 0.0);
  rest_.shoulder = shoulder;
  rest_.elbow = shoulder + upper * out;
  rest_.wrist = rest_.elbow + lower * out;
  rest_.hand = rest_.wrist + hand * out;
}

std::vector<geom::Twist> ArmChain::twists3() const {
  // Raising the arm turns +X towards +Z on the left, i.e. about −Y; the right arm mirrors.
  const Vec3 up_axis(0.0, -outwards(side_), 0.0);
  return {geom::Twist::revolute(up_axis, rest_.shoulder),
          geom::Twist::revolute(up_axis, rest_.elbow),
          // A positive wrist bend turns the hand down.
          geom::Twist::revolute(-up_axis, rest_.wrist)};
}

std::vector<geom::Twist> ArmChain::twists5() const {
  const std::vector<geom::Twist> planar = twists3();
  const Vec3 along = (rest_.elbow - rest_.shoulder).normalized();
  return {geom::Twist::revolute(Vec3(0.0, 0.0, outwards(side_)), rest_.shoulder), planar[0],
          geom::Twist::revolute(along, rest_.shoulder), planar[1], planar[2]};
}

ArmJoints ArmChain::pose(const std::vector<double>& angles) const {
  return pose(angles, Vec3::Zero());
}

ArmJoints ArmChain::pose(const std::vector<double>& angles, const Vec3& shift_per_radian) const {
  std::vector<geom::Twist> twists;
  if (angles.size() == 3) {
    twists = twists3();
  } else if (angles.size() == 5) {
    twists = twists5();
  } else {
    throw std::invalid_argument("an arm chain takes 3 or 5 angles, got " +
                                std::to_string(angles.size()));
  }
  // Each joint moves with the product of the exponentials of the joints before it:
  // the elbow with the shoulder's, the wrist with the shoulder's and the elbow's, …
  const size_t elbow_after = angles.size() == 3 ? 1 : 3;  // twists that move the elbow
  const double elevation = angles[angles.size() == 3 ? 0 : 1];
  Eigen::Matrix4d g = geom::twistExp(geom::Twist{shift_per_radian, Vec3::Zero()}, elevation);
  ArmJoints out;
  out.shoulder = geom::transformPoint(g, rest_.shoulder);
  for (size_t i = 0; i < twists.size(); ++i) {
    g = g * geom::twistExp(twists[i], angles[i]);
    if (i + 1 == elbow_after)
      out.elbow = geom::transformPoint(g, rest_.elbow);
    if (i + 2 == twists.size())
      out.wrist = geom::transformPoint(g, rest_.wrist);
  }
  out.hand = geom::transformPoint(g, rest_.hand);
  return out;
}

}  // namespace bodybooth::motion
