#include "host/recon/body.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace bodybooth::recon {
namespace {

using camera::Camera;

// Drillis & Contini (1966): knee and ankle joint heights as fractions of the stature.
constexpr double kKneeHeight = 0.285;
constexpr double kAnkleHeight = 0.039;

constexpr const char* kLegJoints[] = {"l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle"};

Vec2 joint(const ViewInput& view, const char* view_name, const std::string& name) {
  const auto it = view.joints.find(name);
  if (it == view.joints.end()) {
    throw ReconError(std::string(view_name) + " view: no joint \"" + name + "\"");
  }
  if (!it->second.allFinite()) {
    throw ReconError(std::string(view_name) + " view: joint \"" + name + "\" is not finite");
  }
  return it->second;
}

Vec3 centreOf(const Slice& s) {
  return 0.25 * (s.corners[0] + s.corners[1] + s.corners[2] + s.corners[3]);
}

// The slice of a non-empty stack whose front-view row is nearest `row`.
const Slice& nearestSlice(const std::vector<Slice>& slices, double row) {
  return *std::min_element(slices.begin(), slices.end(), [&](const Slice& a, const Slice& b) {
    return std::abs(a.image_coord - row) < std::abs(b.image_coord - row);
  });
}

std::optional<Vec3> onPlane(const Camera& cam, const Vec2& pixel, const geom::Plane& plane) {
  const Camera::Ray r = cam.ray(pixel);
  const auto hit = geom::intersectLinePlane(plane, r.origin, r.at(1.0));
  if (!hit || hit->u <= 0)
    return std::nullopt;
  return hit->point;
}

std::optional<Vec3> triangulate(const Camera& a, const Vec2& pa, const Camera& b, const Vec2& pb) {
  const Camera::Ray ra = a.ray(pa);
  const Camera::Ray rb = b.ray(pb);
  const auto c = geom::closestPoints(ra.origin, ra.at(1.0), rb.origin, rb.at(1.0));
  if (!c)
    return std::nullopt;
  return c->midpoint();
}

// The arm alone: along the upper arm, what lies below the armpit belongs to the torso's
// side, not to the arm (the arm's own run ends at the armpit in a T-pose).
cv::Mat armOnly(const cv::Mat& mask, const Vec2& shoulder, const Vec2& elbow, const Vec2& armpit) {
  cv::Mat out = mask.clone();
  const int x0 = static_cast<int>(std::lround(std::min(shoulder.x(), elbow.x())));
  const int x1 = static_cast<int>(std::lround(std::max(shoulder.x(), elbow.x())));
  const int y0 = std::max(0, static_cast<int>(std::floor(armpit.y())) + 1);
  if (y0 < out.rows && x1 >= x0) {
    const cv::Rect below(std::max(0, x0), y0, std::min(out.cols - 1, x1) - std::max(0, x0) + 1,
                         out.rows - y0);
    if (below.width > 0)
      out(below).setTo(0);
  }
  return out;
}

}  // namespace

void ReconOptions::check() const {
  section.check();
  if (!(row_step_px > 0 && row_step_px <= 20)) {
    throw std::invalid_argument("recon options: row_step_px = " + std::to_string(row_step_px) +
                                " is outside (0, 20]");
  }
  if (!(column_step_px > 0 && column_step_px <= 20)) {
    throw std::invalid_argument("recon options: column_step_px = " +
                                std::to_string(column_step_px) + " is outside (0, 20]");
  }
  if (smooth_radius < 0 || smooth_radius > 10) {
    throw std::invalid_argument("recon options: smooth_radius = " + std::to_string(smooth_radius) +
                                " is outside [0, 10]");
  }
}

Body reconstructBody(const BodyInput& in, const Camera& front, const Camera& side,
                     const ReconOptions& options) {
  options.check();
  auto checkMask = [](const ViewInput& v, const Camera& cam, const char* name) {
    if (v.mask.empty() || v.mask.type() != CV_8UC1) {
      throw ReconError(std::string(name) + " view: no 8-bit silhouette mask");
    }
    if (v.mask.cols != cam.width || v.mask.rows != cam.height) {
      throw ReconError(std::string(name) + " view: the mask is " + std::to_string(v.mask.cols) +
                       "×" + std::to_string(v.mask.rows) + " but the " + cam.name +
                       " camera was calibrated at " + std::to_string(cam.width) + "×" +
                       std::to_string(cam.height));
    }
  };
  checkMask(in.front, front, "front");
  checkMask(in.side, side, "side");
  checkMask(in.arms_side, front, "arms-side");

  const Vec2 head_top = joint(in.front, "front", "head_top");
  const Vec2 skullbase = joint(in.front, "front", "skullbase");
  const Vec2 l_armpit = joint(in.front, "front", "l_armpit");
  const Vec2 r_armpit = joint(in.front, "front", "r_armpit");
  if (!in.front.cut_row) {
    throw ReconError("front view: no cut line (the top of the leg gap)");
  }
  Body body;

  // The standing spot on the body axis: the skull base, triangulated when the side view
  // has it, else the world origin (the cube's standing spot).
  Vec3 axis_point = Vec3::Zero();
  const auto side_skull = in.side.joints.find("skullbase");
  const auto side_top = in.side.joints.find("head_top");
  if (side_skull != in.side.joints.end()) {
    if (const auto p = triangulate(front, skullbase, side, side_skull->second))
      axis_point = *p;
  }

  // Torso and head (§6.2).
  HorizontalSlicing torso;
  torso.front = &front;
  torso.side = &side;
  torso.front_mask = &in.front.mask;
  torso.side_mask = &in.side.mask;
  torso.first_row = skullbase.y();
  torso.last_row = *in.front.cut_row - 2.0;  // the cut row itself already shows the leg gap
  torso.step_px = options.row_step_px;
  torso.centre_column = skullbase.x();
  const Vec2& image_left = l_armpit.x() < r_armpit.x() ? l_armpit : r_armpit;
  const Vec2& image_right = l_armpit.x() < r_armpit.x() ? r_armpit : l_armpit;
  torso.clip_left = HorizontalSlicing::Clip{image_left.x(), image_left.y() + 0.5};
  torso.clip_right = HorizontalSlicing::Clip{image_right.x(), image_right.y() + 0.5};
  torso.correction = options.correction;
  torso.axis_point = axis_point;
  if (torso.last_row - torso.first_row < 10) {
    throw ReconError("torso: the cut line is not below the skull base");
  }
  try {
    body.torso = sliceHorizontally(torso, options.section, options.section.torso_exponent, "torso");
    smoothSlices(body.torso, options.smooth_radius, options.section,
                 options.section.torso_exponent);
  } catch (const SliceError& e) {
    throw ReconError(e.what());
  }
  body.armpit_height_m =
      centreOf(nearestSlice(body.torso, std::max(l_armpit.y(), r_armpit.y()))).z();
  HorizontalSlicing head = torso;
  head.first_row = head_top.y() + 1.0;  // the top pixel row is a point, not a slice
  head.last_row = skullbase.y();
  head.centre_column = 0.5 * (head_top.x() + skullbase.x());
  head.clip_left.reset();
  head.clip_right.reset();
  std::vector<Slice> head_slices;
  try {
    head_slices = sliceHorizontally(head, options.section, options.section.torso_exponent, "head");
    smoothSlices(head_slices, options.smooth_radius, options.section,
                 options.section.torso_exponent);
  } catch (const SliceError& e) {
    throw ReconError(e.what());
  }

  // Mid-plane (§6.3.2) from the torso slice nearest the shoulder joints.
  const Vec2 l_shoulder = joint(in.front, "front", "l_shoulder");
  const Vec2 r_shoulder = joint(in.front, "front", "r_shoulder");
  const double shoulder_row = 0.5 * (l_shoulder.y() + r_shoulder.y());
  const Slice& ref = nearestSlice(body.torso, shoulder_row);
  const Vec3 v1 = 0.5 * (ref.corners[1] + ref.corners[2] - ref.corners[0] - ref.corners[3]);
  const Vec3 v2 = 0.5 * (ref.corners[2] + ref.corners[3] - ref.corners[0] - ref.corners[1]);
  Vec3 up = v1.cross(v2);  // n' (6.3.3)
  if (up.z() < 0)
    up = -up;
  Vec3 forward = up.cross(v1);  // n (6.3.4)
  const Vec3 ref_centre = centreOf(ref);
  if (forward.dot(front.centre() - ref_centre) < 0)
    forward = -forward;
  if (up.norm() < 1e-9 || forward.norm() < 1e-9) {
    throw ReconError("integration: the slice at the shoulders is degenerate");
  }
  body.mid_plane = geom::Plane::fromPointNormal(ref_centre, forward);
  body.frame.col(0) = up.cross(forward).normalized();
  body.frame.col(1) = up.normalized();
  body.frame.col(2) = forward.normalized();

  // 3D joints: head top and skull base triangulated from both views, the arm joints on the
  // mid-plane (§6.4).
  auto onMid = [&](const std::string& name) {
    const auto p = onPlane(front, joint(in.front, "front", name), body.mid_plane);
    if (!p)
      throw ReconError("integration: the ray of " + name + " misses the mid-plane");
    body.joints[name] = *p;
  };
  for (const char* name : {"l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
                           "l_fingertip", "r_fingertip"})
    onMid(name);
  if (side_top != in.side.joints.end() && side_skull != in.side.joints.end()) {
    const auto top = triangulate(front, head_top, side, side_top->second);
    const auto base = triangulate(front, skullbase, side, side_skull->second);
    if (!top || !base)
      throw ReconError("integration: the head's rays from the two cameras are parallel");
    body.joints["head_top"] = *top;
    body.joints["skullbase"] = *base;
  } else {
    onMid("head_top");
    onMid("skullbase");
  }

  // The legs' joints (the whole body, 2D from the appliance): the hips and the crotch on the
  // mid-plane, as the arms' joints; knees and ankles where the front view's ray meets the
  // plane of the side view's column through them: the side view gives their depth, the front
  // view, which sees the legs apart, their breadth and height. These give the legs' axes; the
  // knees and ankles then move to their heights in the legs' cuts (below).
  for (const char* name : {"l_hip", "r_hip", "crotch"}) {
    if (in.front.joints.contains(name))
      onMid(name);
  }
  for (const char* name : {"l_knee", "r_knee", "l_ankle", "r_ankle"}) {
    const auto f = in.front.joints.find(name);
    const auto s = in.side.joints.find(name);
    if (f == in.front.joints.end() || s == in.side.joints.end())
      continue;
    // The plane through the side camera's centre and the column: two of its rays span it.
    const Camera::Ray at = side.ray(s->second);
    const Camera::Ray below = side.ray(s->second + Vec2(0, 100));
    const auto p = onPlane(
        front, f->second,
        geom::Plane::fromPointNormal(at.origin, at.direction.cross(below.direction).normalized()));
    if (!p)
      throw ReconError(std::string("integration: the front view's ray of ") + name +
                       " misses the side view's plane through it");
    body.joints[name] = *p;
  }

  // Legs and feet (the whole body): each leg sliced from the crotch to the sole, split at the
  // knee and the ankle; the boundary slice belongs to both segments, as at the elbow.
  std::optional<double> legs_top_z;  // world z of the legs' first slices
  const bool has_legs = std::all_of(std::begin(kLegJoints), std::end(kLegJoints),
                                    [&](const char* name) { return body.joints.contains(name); });
  if (has_legs) {
    // The legs begin at the crotch. Without one (legs together, or a skirt) they begin at the
    // hips, or where the torso ends if that is higher: the appliance cuts touching legs at
    // the hips, and a skirt at its hem, so the torso's slices below the hips go and the lower
    // body there is parted into the legs instead, at its middle.
    const double hips_z = 0.5 * (body.joints.at("l_hip").z() + body.joints.at("r_hip").z());
    const double top_z = body.joints.contains("crotch")
                             ? body.joints.at("crotch").z()
                             : std::max(hips_z, centreOf(body.torso.back()).z());
    while (body.torso.size() > 2 && centreOf(body.torso.back()).z() < top_z)
      body.torso.pop_back();
    // About one front-view pixel per slice at the legs, as the torso's rows.
    const double step_m =
        options.row_step_px * front.depth(body.joints.at("l_hip")) / front.k(0, 0);
    // The legs' axes as the views place them; the knees and ankles then move to their heights.
    const std::map<std::string, Vec3> seen = body.joints;
    const double stature = body.joints.at("head_top").z();
    for (const std::string side_name : {"l", "r"}) {
      const std::string p = side_name + "_";
      const std::string o = side_name == "l" ? "r_" : "l_";
      LegSlicing leg;
      leg.front = &front;
      leg.side = &side;
      leg.front_mask = &in.front.mask;
      leg.side_mask = &in.side.mask;
      leg.axis = {seen.at(p + "hip"), seen.at(p + "knee"), seen.at(p + "ankle")};
      leg.other_axis = {seen.at(o + "hip"), seen.at(o + "knee"), seen.at(o + "ankle")};
      leg.top_z = top_z;
      leg.bottom_z = 0.5 * step_m;
      leg.step_m = step_m;
      std::vector<Slice> slices;
      const std::string name = (side_name == "l" ? "left" : "right") + std::string(" leg");
      try {
        slices = sliceLeg(leg, options.section, options.section.limb_exponent, name);
        smoothSlices(slices, options.smooth_radius, options.section, options.section.limb_exponent);
      } catch (const SliceError& e) {
        throw ReconError(e.what());
      }
      // The knee and the ankle at Drillis & Contini's heights, 0.285 and 0.039 of the stature,
      // in the middle of the leg's cut there. In the front view the knee has no mark of its own
      // (the leg's width profile has its waist centimetres below the joint), and its height as a
      // proportion of the silhouette reads 2-4 cm low: the feet reach towards the camera below
      // the floor line under the body. In 3D the stature and the floor are exact.
      const double knee_z = kKneeHeight * stature;
      const double ankle_z = kAnkleHeight * stature;
      for (const auto& [joint, z] : {std::pair{p + "knee", knee_z}, {p + "ankle", ankle_z}}) {
        const Slice& at = *std::min_element(slices.begin(), slices.end(), [&](auto& a, auto& b) {
          return std::abs(a.image_coord - 1000 * z) < std::abs(b.image_coord - 1000 * z);
        });
        const Vec3 centre = centreOf(at);
        body.joints[joint] = {centre.x(), centre.y(), z};
      }
      auto between = [&](double hi, double lo) {
        std::vector<Slice> out;
        for (const Slice& s : slices) {
          const double z = s.image_coord / 1000;
          if (z <= hi + 0.5 * step_m && z >= lo - 0.5 * step_m)
            out.push_back(s);
        }
        if (out.size() < 2) {
          throw ReconError(name + ": fewer than two slices between heights " + std::to_string(lo) +
                           " and " + std::to_string(hi) + " m");
        }
        return out;
      };
      body.parts.push_back({p + "thigh", p + "hip", between(top_z, knee_z)});
      body.parts.push_back({p + "calf", p + "knee", between(knee_z, ankle_z)});
      body.parts.push_back({p + "hindfoot", p + "ankle", between(ankle_z, 0.0)});
      legs_top_z = std::min(legs_top_z.value_or(top_z), slices.front().image_coord / 1000);
      body.legs[side_name] = std::move(slices);
    }
  }

  // Arms and hands (§6.3).
  for (const std::string side_name : {"l", "r"}) {
    const std::string p = side_name + "_";
    const Vec2 f_root = joint(in.front, "front", p + "shoulder");
    const Vec2 f_tip = joint(in.front, "front", p + "fingertip");
    const Vec2 s_root = joint(in.arms_side, "arms-side", p + "shoulder");
    const Vec2 s_tip = joint(in.arms_side, "arms-side", p + "fingertip");
    if (std::abs(f_tip.x() - f_root.x()) < 10 || std::abs(s_tip.x() - s_root.x()) < 10) {
      throw ReconError((side_name == "l" ? "left" : "right") +
                       std::string(" arm: the arm is not stretched out sideways"));
    }
    const cv::Mat front_arm = armOnly(in.front.mask, f_root, joint(in.front, "front", p + "elbow"),
                                      joint(in.front, "front", p + "armpit"));
    const cv::Mat side_arm =
        armOnly(in.arms_side.mask, s_root, joint(in.arms_side, "arms-side", p + "elbow"),
                joint(in.arms_side, "arms-side", p + "armpit"));
    VerticalSlicing arm;
    arm.camera = &front;
    arm.front_mask = &front_arm;
    arm.side_mask = &side_arm;
    arm.front_root = f_root;
    arm.front_tip = f_tip;
    arm.side_root = s_root;
    arm.side_tip = s_tip;
    arm.step_px = options.column_step_px;
    arm.mid_plane = body.mid_plane;
    const double dir = f_tip.x() > f_root.x() ? 1.0 : -1.0;
    const std::pair<const char*, const char*> pieces[] = {
        {"upperarm", "shoulder"}, {"forearm", "elbow"}, {"hand", "wrist"}};
    const std::string ends[] = {p + "shoulder", p + "elbow", p + "wrist", p + "fingertip"};
    std::vector<Part> arm_parts;
    for (int i = 0; i < 3; ++i) {
      arm.first_column = joint(in.front, "front", ends[i]).x();
      // The fingertip column itself is a point: the hand's last slice is one inside it.
      arm.last_column = joint(in.front, "front", ends[i + 1]).x() - (i == 2 ? dir : 0.0);
      const std::string segment = p + pieces[i].first;
      try {
        Part part{segment, p + pieces[i].second,
                  sliceVertically(arm, options.section, options.section.limb_exponent, segment)};
        smoothSlices(part.slices, options.smooth_radius, options.section,
                     options.section.limb_exponent);
        if (dir < 0)
          std::reverse(part.slices.begin(), part.slices.end());
        arm_parts.push_back(std::move(part));
      } catch (const SliceError& e) {
        throw ReconError(e.what());
      }
    }
    // Each piece ends on its neighbour's first slice, so that the surface has no gap there
    // (a slice step wide: a dark ring at the elbow and the wrist).
    for (size_t i = 0; i + 1 < arm_parts.size(); ++i)
      arm_parts[i].slices.push_back(arm_parts[i + 1].slices.front());
    for (Part& part : arm_parts)
      body.parts.push_back(std::move(part));
  }

  // The torso split at vl5: the waist, the narrowest slice between 56 % and 68 % of the
  // stature (the anthropometric waist), else the middle of the torso.
  const double stature = body.joints["head_top"].z();
  auto girthish = [](const Slice& s) {
    double len = 0;
    for (size_t i = 0; i < s.ring.size(); ++i)
      len += (s.ring[i] - s.ring[(i + 1) % s.ring.size()]).norm();
    return len;
  };
  size_t split = body.torso.size() / 2;
  double best = 1e9;
  for (size_t i = 0; i < body.torso.size(); ++i) {
    const double z = centreOf(body.torso[i]).z();
    if (z >= 0.56 * stature && z <= 0.68 * stature && girthish(body.torso[i]) < best) {
      best = girthish(body.torso[i]);
      split = i;
    }
  }
  split = std::clamp<size_t>(split, 1, body.torso.size() - 2);
  body.joints["vl5"] = centreOf(body.torso[split]);
  body.joints["HumanoidRoot"] = centreOf(body.torso.back());
  Part skull{"skull", "skullbase", std::move(head_slices)};
  skull.slices.push_back(body.torso.front());  // the neck without a gap to the torso
  Part l5{"l5", "vl5", {body.torso.begin(), body.torso.begin() + static_cast<long>(split) + 1}};
  Part pelvis{
      "pelvis", "sacroiliac", {body.torso.begin() + static_cast<long>(split), body.torso.end()}};
  // The torso's slices end at the front view's cut row, which lies a few millimetres above
  // the legs' first slices (the crotch in 3D): the pelvis is carried down to them with its
  // last cross-section, so that no band of the groin is open between the parts.
  if (legs_top_z && centreOf(pelvis.slices.back()).z() > *legs_top_z) {
    Slice down = pelvis.slices.back();
    const double dz = *legs_top_z - centreOf(down).z();
    for (Vec3& p : down.ring)
      p.z() += dz;
    for (Vec3& p : down.corners)
      p.z() += dz;
    pelvis.slices.push_back(std::move(down));
  }
  body.parts.insert(body.parts.begin(), {std::move(skull), std::move(l5), std::move(pelvis)});
  return body;
}

}  // namespace bodybooth::recon
