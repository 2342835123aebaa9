// Body measurements from a reconstructed body (DESIGN.md "measurements.json"): the
// thesis's Table 7.1 lengths between 3D joints, the shoulder breadth, and tape-measure
// girths (the convex perimeter of a horizontal cut of the torso surface).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/recon/body.hpp"

namespace bodybooth::recon {

struct Girth {
  double value_mm = 0;
  double height_m = 0;
  std::string method;
};

struct Measurements {
  double stature_m = 0;                      // head top above the floor (z = 0)
  std::map<std::string, double> lengths_mm;  // head, l_upper_arm, …, arm_span, shoulder_breadth
  std::map<std::string, std::string> length_methods;
  std::map<std::string, Girth> girths;  // chest, waist
  std::map<std::string, Vec3> joints_m;
};

// Convex perimeter (metres) of the torso surface cut by the plane z = height; nullopt when
// the plane misses part of the surface.
std::optional<double> girthAt(const std::vector<Slice>& torso, double height_m);

// Throws ReconError when a girth height lies outside the reconstructed torso.
Measurements measure(const Body& body);

// measurements.json: schema "bodybooth.measurements/1", lengths_mm, girths_mm, joints_m,
// each with its method; `notes` are copied in (e.g. "untextured: no colour images").
std::string measurementsJson(const Measurements& m, const std::string& scan_id,
                             const std::vector<std::string>& notes);

}  // namespace bodybooth::recon
