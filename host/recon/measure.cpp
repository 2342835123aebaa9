#include "host/recon/measure.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace bodybooth::recon {

std::optional<double> girthAt(const std::vector<Slice>& torso, double h) {
  if (torso.size() < 2)
    return std::nullopt;
  const size_t n = torso.front().ring.size();
  std::vector<cv::Point2f> cut;
  for (size_t k = 0; k < n; ++k) {
    bool found = false;
    for (size_t i = 0; i + 1 < torso.size() && !found; ++i) {
      const Vec3& a = torso[i].ring[k];
      const Vec3& b = torso[i + 1].ring[k];
      if ((a.z() - h) * (b.z() - h) > 0 || a.z() == b.z())
        continue;
      const double t = (h - a.z()) / (b.z() - a.z());
      const Vec3 p = a + t * (b - a);
      // Millimetres, so that float keeps sub-millimetre precision.
      cut.emplace_back(static_cast<float>(1000 * p.x()), static_cast<float>(1000 * p.y()));
      found = true;
    }
    if (!found)
      return std::nullopt;
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(cut, hull);
  return cv::arcLength(hull, true) / 1000.0;
}

Measurements measure(const Body& body) {
  Measurements m;
  m.joints_m = body.joints;
  const auto& j = body.joints;
  auto dist = [&](const std::string& a, const std::string& b) {
    return 1000.0 * (j.at(a) - j.at(b)).norm();
  };
  m.stature_m = j.at("head_top").z();
  auto length = [&](const std::string& name, const std::string& a, const std::string& b) {
    m.lengths_mm[name] = dist(a, b);
    m.length_methods[name] = a + " to " + b + ", straight line between the 3D points";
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
  m.length_methods["stature"] =
      "head_top above the floor (z = 0 in the cube's world frame), vertical";
  if (j.contains("crotch")) {
    m.lengths_mm["crotch_height"] = 1000.0 * j.at("crotch").z();
    m.length_methods["crotch_height"] =
        "the top of the gap between the legs above the floor, vertical: the inside leg";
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
  m.girths["chest"] = {1000 * *chest, chest_h,
                       "convex perimeter of the torso surface cut at z = 0.72 × stature, or 25 "
                       "mm below the lower armpit where that is lower"};
  Girth waist{1e12, 0,
              "minimum convex perimeter of horizontal cuts every 5 mm for z in "
              "[0.56, 0.68] × stature"};
  for (double h = 0.56 * m.stature_m; h <= 0.68 * m.stature_m; h += 0.005) {
    if (const auto g = girthAt(body.torso, h); g && 1000 * *g < waist.value_mm) {
      waist.value_mm = 1000 * *g;
      waist.height_m = h;
    }
  }
  if (waist.height_m == 0) {
    throw ReconError("measurements: no torso cut between 0.56 and 0.68 × stature for the waist");
  }
  m.girths["waist"] = waist;
  return m;
}

std::string measurementsJson(const Measurements& m, const std::string& scan_id,
                             const std::vector<std::string>& notes) {
  using nlohmann::json;
  json out;
  out["schema"] = "bodybooth.measurements/1";
  out["scan_id"] = scan_id;
  out["frame"] = "world: metres, Z up, origin and axes from the calibration cube";
  out["stature_m"] = m.stature_m;
  json lengths = json::object(), methods = json::object();
  for (const auto& [name, value] : m.lengths_mm) {
    lengths[name] = value;
    methods[name] = m.length_methods.at(name);
  }
  out["lengths_mm"] = lengths;
  json girths = json::object();
  for (const auto& [name, g] : m.girths) {
    girths[name] = {{"value", g.value_mm}, {"height_m", g.height_m}};
    methods[name + "_girth"] = g.method;
  }
  out["girths_mm"] = girths;
  json joints = json::object();
  for (const auto& [name, p] : m.joints_m)
    joints[name] = {p.x(), p.y(), p.z()};
  out["joints_m"] = joints;
  methods["joints_m"] =
      "head_top and skullbase triangulated from the front and side views (closest points of "
      "the two rays); arm joints where their front-view rays meet the mid-plane; vl5 and "
      "HumanoidRoot the centres of the waist and lowest torso slices";
  out["methods"] = methods;
  out["notes"] = notes;
  return out.dump(2) + "\n";
}

}  // namespace bodybooth::recon
