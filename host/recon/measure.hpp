// Body measurements from a reconstructed body (DESIGN.md "measurements.json"): the
// thesis's Table 7.1 lengths between 3D joints, the shoulder breadth, the whole body's
// heights and leg lengths, and tape-measure girths: the convex perimeter of a cut of the
// surface, horizontal for the torso, neck and legs (each leg on its own below the crotch),
// perpendicular to the limb for the upper arm and the wrist.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/recon/body.hpp"

namespace bodybooth::recon {

// How a figure is taken, and the standard's clause that defines it where one does.
struct Definition {
  std::string method;
  std::string standard;  // empty when no standard defines the figure
};

struct Girth {
  double value_mm = 0;
  double height_m = 0;       // horizontal cuts: the cut's height above the floor
  std::optional<Vec3> at_m;  // limb cuts: the cut's centre on the limb's axis, world metres
};

struct Measurements {
  double stature_m = 0;                      // head top above the floor (z = 0)
  std::map<std::string, double> lengths_mm;  // head, l_upper_arm, …, stature, crotch_height, …
  std::map<std::string, Girth> girths;       // chest, waist, hip, neck, l_thigh, …, l_wrist
  std::map<std::string, Definition> length_definitions;
  std::map<std::string, Definition> girth_definitions;
  std::map<std::string, Vec3> joints_m;
};

// Convex perimeter (metres) of a stack of slices cut by the plane z = height; nullopt when
// the plane misses part of the stack.
std::optional<double> girthAt(const std::vector<Slice>& slices, double height_m);

// Throws ReconError when a girth's height lies outside the reconstructed surface.
Measurements measure(const Body& body);

// measurements.json: schema "bodybooth.measurements/2": stature_m, lengths_mm, girths_mm
// ({value, height_m} or {value, at_m}), joints_m, definitions ({lengths_mm, girths_mm}: name →
// {method, standard}); `notes` are copied in (e.g. "untextured: no colour images").
std::string measurementsJson(const Measurements& m, const std::string& scan_id,
                             const std::vector<std::string>& notes);

}  // namespace bodybooth::recon
