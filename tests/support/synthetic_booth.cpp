#include "tests/support/synthetic_booth.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <utility>

namespace bodybooth::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// One primitive of the body, with its colour.
struct Primitive {
  enum class Kind { Capsule, Ellipsoid, EllipticCylinder } kind;
  Vec3 a;      // capsule: one end; ellipsoid/cylinder: centre (cylinder: z ignored)
  Vec3 b;      // capsule: other end; cylinder: (z0, z1, unused)
  Vec3 radii;  // capsule: radii.x(); ellipsoid: per axis; cylinder: x, y
  cv::Vec3b colour;
  cv::Vec3b top_colour;  // ellipsoid: colour of the upper third (hair)
  // Ellipsoid: its axes in the world (columns; world_from_local).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};

// Nearest hit distance along the ray, if any.
std::optional<double> hit(const Primitive& p, const Vec3& o, const Vec3& d) {
  switch (p.kind) {
    case Primitive::Kind::Capsule: {
      // Closest approach between the ray and the segment, clamped to both.
      const Vec3 ab = p.b - p.a;
      const Vec3 ao = o - p.a;
      const double aa = ab.dot(ab), bb = d.dot(d), ad = ab.dot(d);
      const double den = aa * bb - ad * ad;
      double s = den > 1e-12 ? (ab.dot(ao) * bb - ad * d.dot(ao)) / den : 0.0;
      s = std::clamp(s, 0.0, 1.0);
      double t = std::max(0.0, (p.a + s * ab - o).dot(d) / bb);
      s = std::clamp((o + t * d - p.a).dot(ab) / aa, 0.0, 1.0);
      t = std::max(0.0, (p.a + s * ab - o).dot(d) / bb);
      const double dist = (o + t * d - (p.a + s * ab)).norm();
      if (dist > p.radii.x())
        return std::nullopt;
      return t;
    }
    case Primitive::Kind::Ellipsoid: {
      const Vec3 oo = (p.axes.transpose() * (o - p.a)).cwiseQuotient(p.radii);
      const Vec3 dd = (p.axes.transpose() * d).cwiseQuotient(p.radii);
      const double qa = dd.dot(dd), qb = 2 * oo.dot(dd), qc = oo.dot(oo) - 1;
      const double disc = qb * qb - 4 * qa * qc;
      if (disc < 0)
        return std::nullopt;
      const double t = (-qb - std::sqrt(disc)) / (2 * qa);
      if (t < 0)
        return std::nullopt;
      return t;
    }
    case Primitive::Kind::EllipticCylinder: {
      const double ox = (o.x() - p.a.x()) / p.radii.x(), oy = (o.y() - p.a.y()) / p.radii.y();
      const double dx = d.x() / p.radii.x(), dy = d.y() / p.radii.y();
      const double qa = dx * dx + dy * dy, qb = 2 * (ox * dx + oy * dy), qc = ox * ox + oy * oy - 1;
      const double disc = qb * qb - 4 * qa * qc;
      if (qa < 1e-12 || disc < 0)
        return std::nullopt;
      double t0 = (-qb - std::sqrt(disc)) / (2 * qa);
      double t1 = (-qb + std::sqrt(disc)) / (2 * qa);
      const double z0 = p.b.x(), z1 = p.b.y();
      if (std::abs(d.z()) > 1e-12) {
        double s0 = (z0 - o.z()) / d.z(), s1 = (z1 - o.z()) / d.z();
        if (s0 > s1)
          std::swap(s0, s1);
        t0 = std::max(t0, s0);
        t1 = std::min(t1, s1);
      } else if (o.z() < z0 || o.z() > z1) {
        return std::nullopt;
      }
      if (t0 > t1 || t1 < 0)
        return std::nullopt;
      return std::max(t0, 0.0);
    }
  }
  return std::nullopt;
}

bool inside(const Primitive& p, const Vec3& q) {
  switch (p.kind) {
    case Primitive::Kind::Capsule: {
      const Vec3 ab = p.b - p.a;
      const double s = std::clamp((q - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      return (q - (p.a + s * ab)).norm() <= p.radii.x();
    }
    case Primitive::Kind::Ellipsoid:
      return (p.axes.transpose() * (q - p.a)).cwiseQuotient(p.radii).squaredNorm() <= 1.0;
    case Primitive::Kind::EllipticCylinder: {
      const double x = (q.x() - p.a.x()) / p.radii.x(), y = (q.y() - p.a.y()) / p.radii.y();
      return x * x + y * y <= 1.0 && q.z() >= p.b.x() && q.z() <= p.b.y();
    }
  }
  return false;
}

Vec3 armDirection(int side, double elevation_deg) {
  return {side * std::cos(elevation_deg * kDeg), 0.0, std::sin(elevation_deg * kDeg)};
}

struct Skeleton {
  std::map<std::string, Vec3> joints;
  std::vector<Primitive> primitives;
};

Skeleton build(const BodyShape& b, Pose pose) {
  Skeleton sk;
  const double k = b.stature / 1.72;
  const Vec3 head_radii(0.075 * k, 0.095 * k, 0.115 * k);
  const Vec3 head_centre(0, 0, b.stature - b.hair - head_radii.z());
  const double neck_radius = 0.055 * k;
  // The chin: where the head's outline is as narrow as the neck; the skull base is there.
  const double chin =
      head_centre.z() - head_radii.z() * std::sqrt(1.0 - std::pow(neck_radius / head_radii.x(), 2));
  // Head and neck lean sideways about the neck's base.
  const Vec3 neck_base(0, 0, b.shoulder_height - b.arm_radius);
  const Eigen::Matrix3d lean =
      Eigen::AngleAxisd(pose.head_tilt_deg * kDeg, Vec3::UnitY()).toRotationMatrix();
  auto leant = [&](const Vec3& p) -> Vec3 { return neck_base + lean * (p - neck_base); };
  sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                           leant(head_centre),
                           {},
                           head_radii,
                           b.skin,
                           b.hair_colour,
                           lean});
  if (b.hair > 0) {
    // Hair over the skull: a cap from the temples up, b.hair thick at the top.
    const Vec3 cap_centre = head_centre + Vec3(0, 0, 0.35 * head_radii.z());
    const Vec3 cap_radii(head_radii.x() + 0.6 * b.hair, head_radii.y() + 0.6 * b.hair,
                         0.65 * head_radii.z() + b.hair);
    sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                             leant(cap_centre),
                             {},
                             cap_radii,
                             b.hair_colour,
                             b.hair_colour,
                             lean});
  }
  sk.joints["head_top"] = leant({0, 0, b.stature});
  sk.primitives.push_back({Primitive::Kind::Capsule,
                           leant({0, 0, chin}),
                           leant({0, 0, b.shoulder_height}),
                           {neck_radius, 0, 0},
                           b.skin,
                           b.skin});
  sk.joints["skullbase"] = leant({0, 0, chin});
  sk.joints["neck_base"] = neck_base;
  // Shoulders and chest: square, one capsule across the joints; sloped, a capsule from the
  // neck down to each joint.
  const double sw = b.shoulder_half_width;
  const double chest = b.chest_half_width > 0 ? b.chest_half_width : 0.95 * sw;
  const double hips = b.hip_half_width > 0 ? b.hip_half_width : 0.9 * sw;
  if (b.shoulder_drop > 0) {
    for (int side : {-1, 1}) {
      sk.primitives.push_back({Primitive::Kind::Capsule,
                               {side * 0.3 * sw, 0, b.shoulder_height + b.shoulder_drop},
                               {side * sw, 0, b.shoulder_height},
                               {b.arm_radius * 1.15, 0, 0},
                               b.shirt,
                               b.shirt});
    }
  } else {
    sk.primitives.push_back({Primitive::Kind::Capsule,
                             {-sw, 0, b.shoulder_height},
                             {sw, 0, b.shoulder_height},
                             {b.arm_radius * 1.15, 0, 0},
                             b.shirt,
                             b.shirt});
  }
  const double loose = b.loose_shirt ? 0.025 : 0.0;
  sk.primitives.push_back(
      {Primitive::Kind::EllipticCylinder,
       {0, 0, 0},
       {b.hip_height - 0.02 - (b.loose_shirt ? 0.08 * k : 0.0), b.shoulder_height, 0},
       {chest + loose, b.torso_half_depth + loose, 0},
       b.shirt,
       b.shirt});
  sk.primitives.push_back({Primitive::Kind::EllipticCylinder,
                           {0, 0, 0},
                           {b.hip_height - 0.09 * k, b.hip_height + 0.03, 0},
                           {hips, 0.95 * b.torso_half_depth, 0},
                           b.trousers,
                           b.trousers});
  if (b.bust > 0) {
    for (int side : {-1, 1}) {
      const double r = 0.065 * k;
      sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                               {side * 0.45 * chest, -b.torso_half_depth - loose + r - b.bust,
                                b.shoulder_height - 0.2 * k},
                               {},
                               {r, r, 0.8 * r},
                               b.shirt,
                               b.shirt});
    }
  }
  if (b.belly > 0) {
    // Forward by b.belly and sideways by half as much, about the navel.
    const double depth = b.torso_half_depth + loose + b.belly;
    sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                             {0, 0, b.hip_height + 0.13 * k},
                             {},
                             {chest + loose + 0.5 * b.belly, depth, 0.15 * k},
                             b.shirt,
                             b.shirt});
  }
  if (b.skirt) {
    sk.primitives.push_back({Primitive::Kind::EllipticCylinder,
                             {0, 0, 0},
                             {0.55 * b.hip_height, b.hip_height + 0.03, 0},
                             {hips + 0.04 * k, b.torso_half_depth + 0.03 * k, 0},
                             b.trousers,
                             b.trousers});
  }
  // Legs, feet apart, or straight down and pressed together (no gap anywhere between them):
  // a thigh that tapers from the hip to the knee, a calf below the knee, a slim ankle and a
  // foot reaching forward of it, in the trousers' colour (shoes alike). The joints: the hip
  // joint inside the pelvis, the knee and the ankle on the straight line from it to the foot.
  const double leg_scale = b.leg_scale;
  const double knee_radius = 0.048 * k * leg_scale;
  const double calf_radius = 0.056 * k * leg_scale;
  const double ankle_radius = 0.032 * k * leg_scale;
  const double hip_apart = 0.09 * k;  // the hip joints' half-distance with the feet apart
  const double foot_x = b.feet_apart ? 0.13 * k : 0.9 * ankle_radius;
  const double hip_x = b.feet_apart ? hip_apart : 0.9 * ankle_radius;
  // The thighs no wider than the pelvis where they can (a thigh's outer edge is the hips'
  // outline), and never slimmer than the calves.
  const double thigh_radius =
      std::min(0.085 * k * leg_scale, std::max(0.95 * (hips - hip_apart), 1.1 * calf_radius));
  const double knee_z = b.knee_height > 0 ? b.knee_height : 0.285 * b.stature;
  const double ankle_z = b.ankle_height > 0 ? b.ankle_height : 0.039 * b.stature;
  const double foot_length = 0.152 * b.stature;
  // An ellipsoid from `from` to `to` (its long semi-axis half their distance and `stretch`
  // more), `radius` across.
  auto spindle = [&](const Vec3& from, const Vec3& to, double radius, double stretch) {
    const Vec3 axis = (to - from).normalized();
    Eigen::Matrix3d axes;
    axes.col(2) = axis;
    axes.col(0) = axis.cross(Vec3::UnitY()).normalized();
    axes.col(1) = axes.col(2).cross(axes.col(0));
    sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                             0.5 * (from + to),
                             {},
                             {radius, radius, (0.5 + stretch) * (to - from).norm()},
                             b.trousers,
                             b.trousers,
                             axes});
  };
  for (int side : {-1, 1}) {
    const std::string p = side > 0 ? "l_" : "r_";
    const Vec3 hip(side * hip_x, 0, b.hip_height);
    const Vec3 ankle(side * foot_x, 0, ankle_z);
    const Vec3 knee = hip + (ankle - hip) * ((b.hip_height - knee_z) / (b.hip_height - ankle_z));
    sk.joints[p + "hip"] = hip;
    sk.joints[p + "knee"] = knee;
    sk.joints[p + "ankle"] = ankle;
    // The thigh's bulk in its upper two thirds, over a capsule as slim as the knee.
    spindle(hip + 0.05 * (knee - hip), knee - 0.3 * (knee - hip), thigh_radius, 0.25);
    sk.primitives.push_back(
        {Primitive::Kind::Capsule, hip, knee, {knee_radius, 0, 0}, b.trousers, b.trousers});
    // The calf below the knee, over a shank that narrows to the ankle.
    spindle(knee + 0.12 * (ankle - knee), knee + 0.6 * (ankle - knee), calf_radius, 0.1);
    sk.primitives.push_back({Primitive::Kind::Capsule,
                             knee,
                             knee + 0.5 * (ankle - knee),
                             {0.5 * (knee_radius + ankle_radius), 0, 0},
                             b.trousers,
                             b.trousers});
    // The shank narrows down to the ankle, where the malleoli widen it again.
    spindle(knee + 0.5 * (ankle - knee), ankle, 0.5 * (knee_radius + ankle_radius), -0.1);
    sk.primitives.push_back(
        {Primitive::Kind::Capsule, knee, ankle, {ankle_radius, 0, 0}, b.trousers, b.trousers});
    sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                             ankle,
                             {},
                             {1.15 * ankle_radius, 1.1 * ankle_radius, 0.9 * ankle_radius},
                             b.trousers,
                             b.trousers});
    // The foot: a capsule lying on the floor, the heel a quarter of its length behind the
    // ankle, the toes the rest forward (-Y); heel and toe are its ends.
    const double r = 0.35 * ankle_z * std::max(1.0, leg_scale);
    const Vec3 heel = {ankle.x(), ankle.y() + 0.25 * foot_length, r};
    const Vec3 toe = {ankle.x(), ankle.y() - 0.75 * foot_length, r};
    sk.joints[p + "heel"] = heel;
    sk.joints[p + "toe"] = toe;
    // Two capsules side by side: a foot is wider than it is high, and wider on heavy legs.
    const double across = std::min(0.9, 0.7 * leg_scale) * r;
    for (double offset : {-across, across}) {
      const Vec3 beside(offset, 0, 0);
      sk.primitives.push_back({Primitive::Kind::Capsule,
                               heel + beside - Vec3(0, r, 0),
                               toe + beside + Vec3(0, r, 0),
                               {r, 0, 0},
                               b.trousers,
                               b.trousers});
    }
  }
  // Arms.
  const double upper_elevation = pose.upper_elevation_deg;
  const double fore_elevation = upper_elevation + pose.elbow_flexion_deg;
  for (int side : {-1, 1}) {
    const std::string p = side > 0 ? "l_" : "r_";
    const Vec3 shoulder(side * sw, 0, b.shoulder_height);
    const Vec3 elbow = shoulder + b.upper_arm * armDirection(side, upper_elevation);
    const Vec3 wrist = elbow + b.lower_arm * armDirection(side, fore_elevation);
    const Vec3 hand_dir = armDirection(side, fore_elevation - pose.wrist_bend_deg);
    const Vec3 tip = wrist + b.hand * hand_dir;
    sk.joints[p + "shoulder"] = shoulder;
    sk.joints[p + "elbow"] = elbow;
    sk.joints[p + "wrist"] = wrist;
    sk.joints[p + "fingertip"] = tip;
    // The flexor side of each segment: up in the frontal plane with the palms forward (the
    // side the forearm flexes to), forward with the palms down.
    const Vec3 upper_flexor =
        pose.palms_forward ? armDirection(side, upper_elevation + 90.0) : Vec3(0, -1, 0);
    const Vec3 fore_flexor =
        pose.palms_forward ? armDirection(side, fore_elevation + 90.0) : Vec3(0, -1, 0);
    const double upper_offset =
        b.elbow_depth > 0 ? std::max(0.0, b.arm_radius - b.elbow_depth) : 0.0;
    const double fore_offset =
        b.elbow_depth > 0 ? std::max(0.0, b.forearm_radius - b.elbow_depth) : 0.0;
    const bool long_sleeves = b.top == BodyShape::Top::LongSleeves;
    const cv::Vec3b arm_colour = long_sleeves ? b.shirt : b.skin;
    sk.primitives.push_back({Primitive::Kind::Capsule,
                             shoulder,
                             elbow + upper_offset * upper_flexor,
                             {b.arm_radius, 0, 0},
                             arm_colour,
                             arm_colour});
    sk.primitives.push_back({Primitive::Kind::Capsule,
                             elbow + fore_offset * fore_flexor,
                             wrist,
                             {b.forearm_radius, 0, 0},
                             arm_colour,
                             arm_colour});
    if (b.top == BodyShape::Top::ShortSleeves) {
      // A sleeve standing 1.2 cm off the upper arm, to halfway down it.
      sk.primitives.push_back({Primitive::Kind::Capsule,
                               shoulder,
                               shoulder + 0.5 * b.upper_arm * armDirection(side, upper_elevation),
                               {b.arm_radius + 0.012, 0, 0},
                               b.shirt,
                               b.shirt});
    }
    // The hand: flat, wide across the palm, along hand_dir.
    const double thin = 0.014 * k, wide = 0.042 * k;
    const Vec3 radii =
        pose.palms_forward ? Vec3(0.5 * b.hand, thin, wide) : Vec3(0.5 * b.hand, wide, thin);
    Eigen::Matrix3d axes;
    axes.col(0) = hand_dir;
    axes.col(1) = Vec3::UnitY();
    axes.col(2) = hand_dir.cross(Vec3::UnitY());
    sk.primitives.push_back({Primitive::Kind::Ellipsoid,
                             wrist + 0.5 * b.hand * hand_dir,
                             {},
                             radii,
                             b.skin,
                             b.skin,
                             axes});
  }
  // A step aside moves every point (a capsule's b is its other end; a cylinder's, its z range).
  const Vec3 step(pose.sideways_m, 0, 0);
  for (auto& [name, joint] : sk.joints)
    joint += step;
  for (Primitive& p : sk.primitives) {
    p.a += step;
    if (p.kind == Primitive::Kind::Capsule)
      p.b += step;
  }
  return sk;
}

}  // namespace

const Pose Pose::TPose{0, 0, 0, false, 0};
const Pose Pose::JointView{-20, 65, 45, true, 0};
const Pose Pose::ArmsSide{0, 0, 0, true, 0};

Eigen::Vector2d PinholeCamera::project(const Vec3& world) const {
  const Vec3 c = k * (r * world + t);
  return {c.x() / c.z(), c.y() / c.z()};
}

Vec3 PinholeCamera::ray(double u, double v) const {
  const Vec3 in_camera = k_inv * Vec3(u, v, 1.0);
  return (r.transpose() * in_camera).normalized();
}

namespace {
PinholeCamera camera(cv::Size size, const Eigen::Matrix3d& r, const Vec3& centre) {
  const double f = 995.5556 * size.width / 1280.0;
  PinholeCamera c;
  c.k << f, 0, (size.width - 1) / 2.0, 0, f, (size.height - 1) / 2.0, 0, 0, 1;
  c.k_inv = c.k.inverse();
  c.r = r;
  c.t = -r * centre;
  c.size = size;
  return c;
}
}  // namespace

PinholeCamera frontCamera(cv::Size size) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return camera(size, r, {0, -3.30, 1.30});
}

PinholeCamera sideCamera(cv::Size size) {
  Eigen::Matrix3d r;
  r << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return camera(size, r, {-3.10, 0, 1.30});
}

BodyShape randomShape(unsigned seed) {
  std::mt19937 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  BodyShape b;
  b.stature = uniform(1.50, 1.95);
  const double k = b.stature / 1.72;
  // Proportions of stature after adult anthropometric tables, each varied by about ±8 %.
  b.shoulder_half_width = 0.105 * b.stature * uniform(0.9, 1.1);
  b.shoulder_height = 0.818 * b.stature * uniform(0.98, 1.02);
  b.upper_arm = 0.145 * b.stature * uniform(0.92, 1.08);
  b.lower_arm = 0.148 * b.stature * uniform(0.92, 1.08);
  b.hand = 0.110 * b.stature * uniform(0.92, 1.08);
  b.arm_radius = 0.045 * k * uniform(0.85, 1.2);
  b.forearm_radius = 0.034 * k * uniform(0.85, 1.15);
  b.torso_half_depth = 0.12 * k * uniform(0.85, 1.25);
  b.hip_height = 0.52 * b.stature * uniform(0.97, 1.03);
  // Clothing the booth can see: not curtain blue (blue channel not dominant) and not floor
  // grey (red at least 25 % above blue) — the same advice a booth operator gives.
  auto garment = [&]() {
    const int r = static_cast<int>(uniform(60, 240));
    const int g = static_cast<int>(uniform(0.4 * r, 1.05 * r));
    const int bl = static_cast<int>(uniform(0.2 * r, std::min(0.8 * r, 1.0 * g)));
    return cv::Vec3b(static_cast<uint8_t>(bl), static_cast<uint8_t>(g), static_cast<uint8_t>(r));
  };
  b.shirt = garment();
  b.trousers = garment();
  const double tone = uniform(0.45, 1.0);
  b.skin = cv::Vec3b(static_cast<uint8_t>(120 * tone), static_cast<uint8_t>(150 * tone),
                     static_cast<uint8_t>(205 * tone));
  return b;
}

BodyShape populationShape(unsigned seed) {
  // Another stream than randomShape's, so that seed n is not randomShape(n) rebuilt.
  std::mt19937 rng(seed * 2654435761u + 97u);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto chance = [&](double p) { return uniform(0.0, 1.0) < p; };
  BodyShape b = randomShape(static_cast<unsigned>(rng()));
  b.stature = uniform(1.45, 2.00);
  const double k = b.stature / 1.72;
  b.shoulder_half_width = 0.105 * b.stature * uniform(0.88, 1.12);
  b.shoulder_height = 0.818 * b.stature * uniform(0.975, 1.025);  // short to long necks
  b.upper_arm = 0.145 * b.stature * uniform(0.92, 1.08);
  b.lower_arm = 0.148 * b.stature * uniform(0.92, 1.08);
  b.hand = 0.110 * b.stature * uniform(0.92, 1.08);
  b.hip_height = 0.52 * b.stature * uniform(0.97, 1.03);
  const double heavy = uniform(0.0, 1.0);  // thin (0) to heavy (1), for the limbs and torso
  b.arm_radius = 0.045 * k * (0.8 + 0.55 * heavy) * uniform(0.95, 1.05);
  b.forearm_radius = 0.034 * k * (0.8 + 0.45 * heavy) * uniform(0.95, 1.05);
  b.leg_scale = (0.8 + 0.5 * heavy) * uniform(0.95, 1.05);
  b.torso_half_depth = 0.12 * k * (0.8 + 0.55 * heavy) * uniform(0.95, 1.05);
  b.chest_half_width = b.shoulder_half_width * uniform(0.8, 1.1);
  b.hip_half_width = b.shoulder_half_width * uniform(0.8, 1.15);
  b.shoulder_drop = chance(0.6) ? uniform(0.01, 0.06) * k : 0.0;
  b.bust = chance(0.35) ? uniform(0.02, 0.06) * k : 0.0;
  b.belly = chance(0.35) ? uniform(0.02, 0.05 + 0.07 * heavy) * k : 0.0;
  b.hair = chance(0.5) ? uniform(0.005, 0.04) : 0.0;
  // Clothing in turn, so that every 20 people hold each kind: a third in each top, a
  // quarter in loose shirts, a fifth in skirts.
  b.top = seed % 3 == 0
              ? BodyShape::Top::Sleeveless
              : (seed % 3 == 1 ? BodyShape::Top::ShortSleeves : BodyShape::Top::LongSleeves);
  b.loose_shirt = seed % 4 == 1;
  b.skirt = seed % 5 == 0;
  b.feet_apart = b.skirt || chance(0.9);
  // The legs' proportions, from a stream of their own (the people above stay who they were):
  // knee and ankle heights each within about ±5 % and ±10 % of the table's.
  std::mt19937 legs(seed * 40503u + 7u);
  b.knee_height = 0.285 * b.stature * std::uniform_real_distribution<double>(0.95, 1.05)(legs);
  b.ankle_height = 0.039 * b.stature * std::uniform_real_distribution<double>(0.9, 1.1)(legs);
  return b;
}

std::string describeBuild(const BodyShape& b) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.2f m", b.stature);
  std::string out = text;
  auto add = [&](bool yes, const char* what) {
    if (yes)
      out += std::string(", ") + what;
  };
  const double sw = b.shoulder_half_width;
  const double chest = b.chest_half_width > 0 ? b.chest_half_width : 0.95 * sw;
  const double hips = b.hip_half_width > 0 ? b.hip_half_width : 0.9 * sw;
  add(chest < 0.87 * sw, "narrow chest");
  add(chest > 1.02 * sw, "broad chest");
  add(b.shoulder_drop > 0.035 * b.stature / 1.72, "sloped shoulders");
  add(b.shoulder_drop == 0, "square shoulders");
  add(b.bust > 0, "bust");
  add(b.belly > 0, "belly");
  add(hips > 1.05 * sw, "wide hips");
  add(b.arm_radius > 0.052 * b.stature / 1.72, "heavy arms");
  add(b.arm_radius < 0.040 * b.stature / 1.72, "thin arms");
  add(b.leg_scale > 1.15, "heavy legs");
  add(b.leg_scale < 0.88, "thin legs");
  add(b.hair > 0.02, "much hair");
  add(b.top == BodyShape::Top::ShortSleeves, "short sleeves");
  add(b.top == BodyShape::Top::LongSleeves, "long sleeves");
  add(b.loose_shirt, "loose shirt");
  add(b.skirt, "skirt");
  add(!b.feet_apart, "feet together");
  return out;
}

ElbowOffsets elbowOffsetsPx(const BodyShape& shape, const PinholeCamera& camera) {
  if (shape.elbow_depth <= 0)
    return {};
  return {sidewaysShiftPx(camera, std::max(0.0, shape.arm_radius - shape.elbow_depth)),
          sidewaysShiftPx(camera, std::max(0.0, shape.forearm_radius - shape.elbow_depth))};
}

double sidewaysShiftPx(const PinholeCamera& camera, double metres) {
  return camera.project({metres, 0, 1}).x() - camera.project({0, 0, 1}).x();
}

std::map<std::string, Vec3> joints3d(const BodyShape& shape, Pose pose) {
  return build(shape, pose).joints;
}

double tapeGirth(const BodyShape& shape, double z, double x_min, double x_max) {
  const Skeleton sk = build(shape, Pose::TPose);
  auto in = [&](double x, double y) {
    const Vec3 q(x, y, z);
    return std::any_of(sk.primitives.begin(), sk.primitives.end(),
                       [&](const Primitive& p) { return inside(p, q); });
  };
  // Each row (y every 1 mm) walked in x every 2 mm; every crossing of the outline refined by
  // bisection to 1e-7 m, and the bounds where the cut reaches them.
  std::vector<cv::Point2f> points;
  auto add = [&](double x, double y) {
    points.emplace_back(static_cast<float>(1000 * x), static_cast<float>(1000 * y));
  };
  for (double y = -0.40; y <= 0.40; y += 0.001) {
    bool was = in(x_min, y);
    if (was)
      add(x_min, y);
    double x_prev = x_min;
    for (double x = x_min + 0.002; x <= x_max + 1e-12; x += 0.002) {
      const bool now = in(x, y);
      if (now != was) {
        double lo = x_prev, hi = x;  // `was` holds at lo, `now` at hi
        while (hi - lo > 1e-7) {
          const double mid = 0.5 * (lo + hi);
          (in(mid, y) == was ? lo : hi) = mid;
        }
        add(0.5 * (lo + hi), y);
      }
      was = now;
      x_prev = x;
    }
    if (was)
      add(x_prev, y);
  }
  if (points.size() < 3)
    return 0;
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return cv::arcLength(hull, true) / 1000.0;
}

double crotchHeight(const BodyShape& shape) {
  const Skeleton sk = build(shape, Pose::TPose);
  for (double z = 0; z < shape.stature; z += 0.001) {
    for (double y = -0.40; y <= 0.40; y += 0.001) {
      const Vec3 q(0, y, z);
      if (std::any_of(sk.primitives.begin(), sk.primitives.end(),
                      [&](const Primitive& p) { return inside(p, q); }))
        return z;
    }
  }
  return shape.stature;
}

cv::Mat renderPlate(const PinholeCamera& camera, unsigned noise_seed) {
  std::mt19937 rng(noise_seed);
  std::normal_distribution<double> noise(0.0, 2.0);
  cv::Mat plate(camera.size, CV_8UC3);
  // The floor meets the curtain 1.2 m behind the standing spot: below that row, grey floor.
  const double horizon =
      camera.k(1, 2) +
      camera.k(1, 1) * 1.30 / (std::hypot(camera.centre().x(), camera.centre().y()) + 1.2);
  for (int y = 0; y < plate.rows; ++y) {
    for (int x = 0; x < plate.cols; ++x) {
      const double shade = 0.9 + 0.15 * x / plate.cols;
      const cv::Vec3d base =
          y < horizon ? cv::Vec3d(185, 72, 35) * shade : cv::Vec3d(150, 146, 147);
      plate.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(base[0] + noise(rng)),
                                            cv::saturate_cast<uint8_t>(base[1] + noise(rng)),
                                            cv::saturate_cast<uint8_t>(base[2] + noise(rng)));
    }
  }
  return plate;
}

Rendered render(const BodyShape& shape, Pose pose, const PinholeCamera& camera,
                const cv::Mat& plate, unsigned noise_seed) {
  const Skeleton sk = build(shape, pose);
  std::mt19937 rng(noise_seed);
  std::normal_distribution<double> noise(0.0, 2.0);
  // Nearest primitive along a ray: its colour, or none.
  auto trace = [&](double u, double v) -> std::optional<cv::Vec3b> {
    const Vec3 o = camera.centre();
    const Vec3 d = camera.ray(u, v);
    double best = 1e18;
    std::optional<cv::Vec3b> colour;
    for (const Primitive& p : sk.primitives) {
      const auto t = hit(p, o, d);
      if (t && *t < best) {
        best = *t;
        const bool top = p.kind == Primitive::Kind::Ellipsoid &&
                         (p.axes.transpose() * (o + *t * d - p.a)).z() > 0.3 * p.radii.z();
        colour = top ? p.top_colour : p.colour;
      }
    }
    return colour;
  };
  // The subject's box in the image, from its joints and a generous margin.
  std::vector<cv::Point2f> projected;
  for (const auto& [name, j] : sk.joints) {
    const auto p = camera.project(j);
    projected.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  for (const Primitive& p : sk.primitives) {
    for (const Vec3& q : {p.a, p.b}) {
      if (p.kind != Primitive::Kind::Capsule)
        continue;
      const auto pp = camera.project(q);
      projected.emplace_back(static_cast<float>(pp.x()), static_cast<float>(pp.y()));
    }
  }
  const int margin = camera.size.width / 12;
  const cv::Rect box =
      (cv::boundingRect(projected) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
      cv::Rect(cv::Point(0, 0), camera.size);

  Rendered out;
  out.image = plate.clone();
  out.mask = cv::Mat::zeros(camera.size, CV_8UC1);
  cv::Mat centre_colour(camera.size, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (const auto c = trace(x, y)) {
        out.mask.at<uint8_t>(y, x) = 255;
        centre_colour.at<cv::Vec3b>(y, x) = *c;
      }
    }
  }
  // Colour: 3×3 supersampling at the silhouette's edge, the centre ray inside.
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      bool edge = false;
      const uint8_t m = out.mask.at<uint8_t>(y, x);
      for (int dy = -1; dy <= 1 && !edge; ++dy) {
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int yy = std::clamp(y + dy, 0, camera.size.height - 1);
          const int xx = std::clamp(x + dx, 0, camera.size.width - 1);
          edge = out.mask.at<uint8_t>(yy, xx) != m;
        }
      }
      if (!edge && !m)
        continue;
      cv::Vec3d sum(0, 0, 0);
      if (edge) {
        for (int sy = -1; sy <= 1; ++sy) {
          for (int sx = -1; sx <= 1; ++sx) {
            const auto c = trace(x + sx / 3.0, y + sy / 3.0);
            const cv::Vec3b v = c ? *c : plate.at<cv::Vec3b>(y, x);
            sum += cv::Vec3d(v[0], v[1], v[2]);
          }
        }
        sum /= 9.0;
      } else {
        const cv::Vec3b v = centre_colour.at<cv::Vec3b>(y, x);
        sum = cv::Vec3d(v[0], v[1], v[2]);
      }
      out.image.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(sum[0] + noise(rng)),
                                                cv::saturate_cast<uint8_t>(sum[1] + noise(rng)),
                                                cv::saturate_cast<uint8_t>(sum[2] + noise(rng)));
    }
  }
  for (const auto& [name, j] : sk.joints)
    out.joints[name] = camera.project(j);
  return out;
}

Capture renderCapture(const BodyShape& shape, cv::Size size, unsigned seed) {
  const PinholeCamera front = frontCamera(size);
  const PinholeCamera side = sideCamera(size);
  Capture c;
  c.plate_front = renderPlate(front, seed * 7 + 1);
  c.plate_side = renderPlate(side, seed * 7 + 2);
  c.views["front"] = render(shape, Pose::TPose, front, c.plate_front, seed * 7 + 3);
  c.views["side"] = render(shape, Pose::TPose, side, c.plate_side, seed * 7 + 4);
  c.views["joint"] = render(shape, Pose::JointView, front, c.plate_front, seed * 7 + 5);
  c.views["arms_side"] = render(shape, Pose::ArmsSide, front, c.plate_front, seed * 7 + 6);
  return c;
}

std::map<std::string, Rendered> writeCapture(const BodyShape& shape,
                                             const std::filesystem::path& dir, cv::Size size,
                                             unsigned seed) {
  namespace fs = std::filesystem;
  fs::create_directories(dir / "images");
  Capture c = renderCapture(shape, size, seed);
  const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, 95};
  const fs::path images = dir / "images";
  cv::imwrite((images / "background_front.jpg").string(), c.plate_front, jpeg);
  cv::imwrite((images / "background_side.jpg").string(), c.plate_side, jpeg);
  cv::imwrite((images / "tpose_front.jpg").string(), c.views["front"].image, jpeg);
  cv::imwrite((images / "tpose_side.jpg").string(), c.views["side"].image, jpeg);
  cv::imwrite((images / "joint_front.jpg").string(), c.views["joint"].image, jpeg);
  cv::imwrite((images / "armsside_front.jpg").string(), c.views["arms_side"].image, jpeg);
  return std::move(c.views);
}

}  // namespace bodybooth::synth
