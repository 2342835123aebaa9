#include "host/recon/measure.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace bodybooth::recon {
namespace {

// Where the plane z = h crosses each ring line (sample k of consecutive slices) of a stack, in
// millimetres (so that float keeps sub-millimetre precision); `missed` counts the ring lines
// it does not cross.
std::vector<cv::Point2f> cutPoints(const std::vector<Slice>& slices, double h, size_t& missed) {
  std::vector<cv::Point2f> cut;
  missed = 0;
  if (slices.size() < 2)
    return cut;
  const size_t n = slices.front().ring.size();
  for (size_t k = 0; k < n; ++k) {
    bool found = false;
    for (size_t i = 0; i + 1 < slices.size() && !found; ++i) {
      const Vec3& a = slices[i].ring[k];
      const Vec3& b = slices[i + 1].ring[k];
      if ((a.z() - h) * (b.z() - h) > 0 || a.z() == b.z())
        continue;
      const double t = (h - a.z()) / (b.z() - a.z());
      const Vec3 p = a + t * (b - a);
      cut.emplace_back(static_cast<float>(1000 * p.x()), static_cast<float>(1000 * p.y()));
      found = true;
    }
    missed += found ? 0 : 1;
  }
  return cut;
}

double hullPerimeterM(const std::vector<cv::Point2f>& points) {
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  return cv::arcLength(hull, true) / 1000.0;
}

// The ring of a limb's slices nearest a point, projected on the plane through it
// perpendicular to the limb's axis: its convex perimeter (metres).
std::optional<double> limbGirth(const std::vector<const Part*>& parts, const Vec3& at,
                                const Vec3& axis) {
  const Slice* nearest = nullptr;
  double best = 1e9;
  for (const Part* part : parts) {
    for (const Slice& s : part->slices) {
      Vec3 centre = Vec3::Zero();
      for (const Vec3& q : s.ring)
        centre += q;
      centre /= static_cast<double>(s.ring.size());
      if ((centre - at).norm() < best) {
        best = (centre - at).norm();
        nearest = &s;
      }
    }
  }
  if (nearest == nullptr || best > 0.03)
    return std::nullopt;
  const Vec3 a = axis.normalized();
  const Vec3 e1 = a.unitOrthogonal();
  const Vec3 e2 = a.cross(e1);
  std::vector<cv::Point2f> points;
  for (const Vec3& q : nearest->ring)
    points.emplace_back(static_cast<float>(1000 * (q - at).dot(e1)),
                        static_cast<float>(1000 * (q - at).dot(e2)));
  return hullPerimeterM(points);
}

// The extreme (largest or smallest) girth of horizontal cuts every 2.5 mm in [lo, hi].
std::optional<Girth> extremeCut(const std::function<std::optional<double>(double)>& cut, double lo,
                                double hi, bool largest) {
  std::optional<Girth> best;
  for (double h = lo; h <= hi + 1e-9; h += 0.0025) {
    const auto g = cut(h);
    if (g && (!best || (largest ? 1000 * *g > best->value_mm : 1000 * *g < best->value_mm)))
      best = Girth{1000 * *g, h, std::nullopt};
  }
  return best;
}

constexpr const char* kIso7250 = "ISO 7250-1:2017";
constexpr const char* kIso8559 = "ISO 8559-1:2017";

}  // namespace

std::optional<double> girthAt(const std::vector<Slice>& slices, double h) {
  size_t missed = 0;
  const auto cut = cutPoints(slices, h, missed);
  if (cut.empty() || missed > 0)
    return std::nullopt;
  return hullPerimeterM(cut);
}

Measurements measure(const Body& body) {
  Measurements m;
  m.joints_m = body.joints;
  const auto& j = body.joints;
  auto dist = [&](const std::string& a, const std::string& b) {
    return 1000.0 * (j.at(a) - j.at(b)).norm();
  };
  m.stature_m = j.at("head_top").z();
  auto length = [&](const std::string& name, const std::string& a, const std::string& b,
                    std::string standard = {}) {
    m.lengths_mm[name] = dist(a, b);
    m.length_definitions[name] = {a + " to " + b + ", straight line between the 3D joints",
                                  std::move(standard)};
  };
  length("head", "head_top", "skullbase");
  for (const std::string s : {"l", "r"}) {
    length(s + "_upper_arm", s + "_shoulder", s + "_elbow");
    length(s + "_lower_arm", s + "_elbow", s + "_wrist");
    length(s + "_hand", s + "_wrist", s + "_fingertip");
  }
  length("arm_span", "l_fingertip", "r_fingertip");
  length("shoulder_breadth", "l_shoulder", "r_shoulder");
  // The whole body, where the scan has the legs' joints.
  m.lengths_mm["stature"] = 1000.0 * m.stature_m;
  m.length_definitions["stature"] = {
      "head_top above the floor (z = 0 in the cube's world frame), vertical",
      std::string(kIso7250) + " 4.1.2 stature (body height)"};
  if (j.contains("crotch")) {
    m.lengths_mm["crotch_height"] = 1000.0 * j.at("crotch").z();
    m.length_definitions["crotch_height"] = {
        "the top of the gap between the legs above the floor, vertical: the inside leg",
        std::string(kIso7250) + " 4.1.7 crotch height; " + kIso8559 + " inside leg length"};
  }
  for (const std::string s : {"l", "r"}) {
    if (j.contains(s + "_hip") && j.contains(s + "_knee"))
      length(s + "_upper_leg", s + "_hip", s + "_knee");
    if (j.contains(s + "_knee") && j.contains(s + "_ankle"))
      length(s + "_lower_leg", s + "_knee", s + "_ankle");
  }

  // The chest at 0.72 × stature (nipple height, as anthropometric surveys take it), but
  // never nearer the armpits than garment charts measure it (1 in below the armhole): above
  // the lower armpit the torso is clipped at the armpits' columns, so a cut there would read
  // the clip, not the chest.
  constexpr double kBelowArmpitM = 0.025;
  const double chest_h = std::min(0.72 * m.stature_m, body.armpit_height_m - kBelowArmpitM);
  const auto chest = girthAt(body.torso, chest_h);
  if (!chest) {
    throw ReconError("measurements: the chest height " + std::to_string(chest_h) +
                     " m (0.72 × stature, or 25 mm below the lower armpit) is outside the "
                     "reconstructed torso");
  }
  m.girths["chest"] = {1000 * *chest, chest_h, std::nullopt};
  m.girth_definitions["chest"] = {
      "convex perimeter of the torso surface cut at z = 0.72 × stature, or 25 mm below the "
      "lower armpit where that is lower",
      std::string(kIso8559) + " chest girth; " + kIso7250 + " chest circumference"};
  const auto torso_cut = [&](double h) { return girthAt(body.torso, h); };
  const auto waist = extremeCut(torso_cut, 0.56 * m.stature_m, 0.68 * m.stature_m, false);
  if (!waist) {
    throw ReconError("measurements: no torso cut between 0.56 and 0.68 × stature for the waist");
  }
  m.girths["waist"] = *waist;
  m.girth_definitions["waist"] = {
      "minimum convex perimeter of horizontal cuts of the torso every 2.5 mm for z in [0.56, "
      "0.68] × stature",
      std::string(kIso8559) + " waist girth; " + kIso7250 + " waist circumference"};

  // The neck: its narrowest horizontal cut from the shoulders' height to 20 mm above the skull
  // base (the skull base is the front view's narrowest row of the neck, where the torso's
  // slices begin; a short neck's narrowest cut may lie just above it, in the head's slices).
  const double shoulder_z = 0.5 * (j.at("l_shoulder").z() + j.at("r_shoulder").z());
  const Part* skull = nullptr;
  for (const Part& part : body.parts)
    skull = part.segment == "skull" ? &part : skull;
  const auto neck_cut = [&](double h) -> std::optional<double> {
    if (const auto g = girthAt(body.torso, h))
      return g;
    return skull ? girthAt(skull->slices, h) : std::nullopt;
  };
  if (const auto neck = extremeCut(neck_cut, shoulder_z, j.at("skullbase").z() + 0.02, false)) {
    m.girths["neck"] = *neck;
    m.girth_definitions["neck"] = {
        "minimum convex perimeter of horizontal cuts of the neck every 2.5 mm from the "
        "shoulder joints' height to 20 mm above the skull base",
        std::string(kIso8559) + " neck girth; " + kIso7250 + " neck circumference"};
  }

  // The hip: the largest cut of the torso and both legs together in [0.44, 0.56] × stature
  // (below the crotch the tape spans both thighs; across the crotch the torso's lowest
  // slices, which lean with the front camera's rows, and the legs' tops are joined).
  const auto hip_cut = [&](double h) -> std::optional<double> {
    size_t missed = 0;
    std::vector<cv::Point2f> all = cutPoints(body.torso, h, missed);
    const bool torso_whole = !all.empty() && missed == 0;
    size_t legs = 0;
    for (const auto& [name, slices] : body.legs) {
      size_t leg_missed = 0;
      const auto cut = cutPoints(slices, h, leg_missed);
      if (!cut.empty() && leg_missed == 0) {
        all.insert(all.end(), cut.begin(), cut.end());
        ++legs;
      }
    }
    if (!torso_whole && legs < 2)
      return std::nullopt;
    return hullPerimeterM(all);
  };
  if (const auto hip = extremeCut(hip_cut, 0.44 * m.stature_m, 0.56 * m.stature_m, true)) {
    m.girths["hip"] = *hip;
    m.girth_definitions["hip"] = {
        "maximum convex perimeter of horizontal cuts of the body (torso and both legs) every "
        "2.5 mm for z in [0.44, 0.56] × stature",
        std::string(kIso8559) + " hip girth"};
  }

  // Each leg on its own below the crotch.
  for (const auto& [s, slices] : body.legs) {
    const auto leg_cut = [&](double h) { return girthAt(slices, h); };
    // The thigh where there is a crotch to measure it from.
    const double crotch_z = j.contains("crotch") ? j.at("crotch").z() : -1.0;
    const double knee_z = j.at(s + "_knee").z();
    if (const auto g = crotch_z > 0 ? extremeCut(leg_cut, crotch_z - 0.10, crotch_z - 0.01, true)
                                    : std::nullopt) {
      m.girths[s + "_thigh"] = *g;
      m.girth_definitions[s + "_thigh"] = {
          "maximum convex perimeter of horizontal cuts of the leg every 2.5 mm from 100 mm to "
          "10 mm below the crotch",
          std::string(kIso8559) + " thigh girth; " + kIso7250 + " thigh circumference"};
    }
    if (const auto g = leg_cut(knee_z)) {
      m.girths[s + "_knee"] = {1000 * *g, knee_z, std::nullopt};
      m.girth_definitions[s + "_knee"] = {
          "convex perimeter of the leg's horizontal cut at the knee joint's height",
          std::string(kIso8559) + " knee girth"};
    }
    if (const auto g = extremeCut(leg_cut, 0.15 * m.stature_m, knee_z - 0.03, true)) {
      m.girths[s + "_calf"] = *g;
      m.girth_definitions[s + "_calf"] = {
          "maximum convex perimeter of horizontal cuts of the leg every 2.5 mm from 0.15 × "
          "stature to 30 mm below the knee joint",
          std::string(kIso8559) + " calf girth; " + kIso7250 + " calf circumference"};
    }
    if (const auto g = extremeCut(leg_cut, 0.04, 0.15 * m.stature_m, false)) {
      m.girths[s + "_ankle"] = *g;
      m.girth_definitions[s + "_ankle"] = {
          "minimum convex perimeter of horizontal cuts of the leg every 2.5 mm from 40 mm to "
          "0.15 × stature above the floor",
          std::string(kIso8559) + " ankle girth"};
    }
  }

  // The arms: cuts perpendicular to the limb, mid upper arm and at the wrist joint.
  std::map<std::string, const Part*> by_segment;
  for (const Part& part : body.parts)
    by_segment[part.segment] = &part;
  for (const std::string s : {"l", "r"}) {
    const std::string p = s + "_";
    if (by_segment.contains(p + "upperarm")) {
      const Vec3 mid = 0.5 * (j.at(p + "shoulder") + j.at(p + "elbow"));
      if (const auto g = limbGirth({by_segment.at(p + "upperarm")}, mid,
                                   j.at(p + "elbow") - j.at(p + "shoulder"))) {
        m.girths[p + "upper_arm"] = {1000 * *g, 0, mid};
        m.girth_definitions[p + "upper_arm"] = {
            "convex perimeter of the arm's cut perpendicular to shoulder → elbow through its "
            "middle",
            std::string(kIso8559) + " upper arm girth"};
      }
    }
    if (by_segment.contains(p + "forearm") && by_segment.contains(p + "hand")) {
      const Vec3 wrist = j.at(p + "wrist");
      if (const auto g = limbGirth({by_segment.at(p + "forearm"), by_segment.at(p + "hand")}, wrist,
                                   wrist - j.at(p + "elbow"))) {
        m.girths[p + "wrist"] = {1000 * *g, 0, wrist};
        m.girth_definitions[p + "wrist"] = {
            "convex perimeter of the arm's cut perpendicular to elbow → wrist through the wrist "
            "joint",
            std::string(kIso8559) + " wrist girth; " + kIso7250 + " wrist circumference"};
      }
    }
  }
  return m;
}

std::string measurementsJson(const Measurements& m, const std::string& scan_id,
                             const std::vector<std::string>& notes) {
  using nlohmann::json;
  json out;
  out["schema"] = "bodybooth.measurements/2";
  out["scan_id"] = scan_id;
  out["frame"] = "world: metres, Z up, origin and axes from the calibration cube";
  out["stature_m"] = m.stature_m;
  auto definition = [](const Definition& d) {
    json j = {{"method", d.method}};
    if (!d.standard.empty())
      j["standard"] = d.standard;
    return j;
  };
  json lengths = json::object(), length_defs = json::object();
  for (const auto& [name, value] : m.lengths_mm) {
    lengths[name] = value;
    length_defs[name] = definition(m.length_definitions.at(name));
  }
  out["lengths_mm"] = lengths;
  json girths = json::object(), girth_defs = json::object();
  for (const auto& [name, g] : m.girths) {
    if (g.at_m)
      girths[name] = {{"value", g.value_mm}, {"at_m", {g.at_m->x(), g.at_m->y(), g.at_m->z()}}};
    else
      girths[name] = {{"value", g.value_mm}, {"height_m", g.height_m}};
    girth_defs[name] = definition(m.girth_definitions.at(name));
  }
  out["girths_mm"] = girths;
  json joints = json::object();
  for (const auto& [name, p] : m.joints_m)
    joints[name] = {p.x(), p.y(), p.z()};
  out["joints_m"] = joints;
  out["definitions"] = {
      {"lengths_mm", length_defs},
      {"girths_mm", girth_defs},
      {"joints_m",
       {{"method",
         "head_top and skullbase triangulated from the front and side views (closest points of "
         "the two rays); arm joints, hips and crotch where their front-view rays meet the "
         "mid-plane; knees and ankles at 0.285 and 0.039 of the stature (Drillis & Contini) "
         "in the middle of the leg's horizontal cut there; vl5 and HumanoidRoot the centres "
         "of the waist and lowest torso slices"}}}};
  out["notes"] = notes;
  return out.dump(2) + "\n";
}

}  // namespace bodybooth::recon
