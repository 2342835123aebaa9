// Kinematic chains of the arms (thesis §2.3–2.4, §7.1–7.2): each joint a zero-pitch twist, a
// pose the product of their exponentials applied to the rest pose.
//
// World frame of the booth: metres, Z up, +X the subject's left, +Y the subject's back. The
// rest pose is the T-pose: the arm straight out sideways, horizontal. Angles follow the
// sample's tracking definitions, measured in the frontal (XZ) plane and mirrored for the
// right arm: shoulder = upper-arm elevation above horizontal, elbow = flexion (0 straight,
// positive towards up), wrist = bend (positive = hand turned down). Radians.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "common/geometry/rotation.hpp"

namespace bodybooth::motion {

using geom::Vec3;

enum class ArmSide { Left, Right };

struct ArmJoints {
  Vec3 shoulder;
  Vec3 elbow;
  Vec3 wrist;
  Vec3 hand;  // end of the hand (fingertip or knuckle, as the rest pose gives it)
};

class ArmChain {
 public:
  // The rest pose from the shoulder and the segment lengths (m).
  ArmChain(ArmSide side, const Vec3& shoulder, double upper, double lower, double hand);

  const ArmJoints& rest() const { return rest_; }
  ArmSide side() const { return side_; }

  // 3 DOF, the thesis's frontal-plane model: shoulder elevation, elbow flexion, wrist bend.
  std::vector<geom::Twist> twists3() const;
  // 5 DOF: shoulder forward/back (about Z), shoulder elevation, upper-arm twist (about its
  // own axis), elbow flexion, wrist bend. With forward/back and twist 0 it equals twists3().
  std::vector<geom::Twist> twists5() const;

  // The joints after applying exp(ξ₁θ₁)…exp(ξₙθₙ) to the rest pose; `angles` has one angle per
  // twist (3 or 5).
  ArmJoints pose(const std::vector<double>& angles) const;

  // The joint-transformed model (§7.2.2): the shoulder itself moves, linearly steered by the
  // shoulder's elevation angle — a pure translation (an infinite-pitch twist) of
  // `shift_per_radian` (m/rad) per radian of elevation, applied before the rotations.
  ArmJoints pose(const std::vector<double>& angles, const Vec3& shift_per_radian) const;

 private:
  ArmSide side_;
  ArmJoints rest_;
};

}  // namespace bodybooth::motion
