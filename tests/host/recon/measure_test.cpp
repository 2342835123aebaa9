// Measurements of a body built by hand: circular torso rings whose girth is known at every
// height, joints at known points.
#include "host/recon/measure.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace bodybooth::recon {
namespace {

constexpr double kPi = std::numbers::pi;

// Radius of the torso at height z: widening upwards, so that every height has its own girth.
double radiusAt(double z) {
  return 0.10 + 0.1 * z;
}

Body cylinderBody(double armpit_height_m) {
  Body body;
  const double stature = 1.80;
  body.joints = {{"head_top", {0, 0, stature}},    {"skullbase", {0, 0, 1.60}},
                 {"l_shoulder", {0.18, 0, 1.45}},  {"r_shoulder", {-0.18, 0, 1.45}},
                 {"l_elbow", {0.46, 0, 1.45}},     {"r_elbow", {-0.46, 0, 1.45}},
                 {"l_wrist", {0.72, 0, 1.45}},     {"r_wrist", {-0.72, 0, 1.45}},
                 {"l_fingertip", {0.91, 0, 1.45}}, {"r_fingertip", {-0.91, 0, 1.45}}};
  for (double z = 1.50; z >= 0.80; z -= 0.005) {
    Slice s;
    for (int k = 0; k < 256; ++k) {
      const double a = 2 * kPi * k / 256;
      s.ring.emplace_back(radiusAt(z) * std::cos(a), radiusAt(z) * std::sin(a), z);
    }
    body.torso.push_back(std::move(s));
  }
  body.armpit_height_m = armpit_height_m;
  return body;
}

// The girth `name` was cut at `height_m` and reads the torso's perimeter there.
void expectCutAt(const Measurements& m, const std::string& name, double height_m) {
  const Girth& g = m.girths.at(name);
  EXPECT_NEAR(g.height_m, height_m, 1e-9) << name;
  EXPECT_NEAR(g.value_mm, 1000 * 2 * kPi * radiusAt(height_m), 0.5) << name;
}

TEST(MeasureTest, ChestAtNippleHeightWhenTheArmpitsAreHigher) {
  expectCutAt(measure(cylinderBody(1.40)), "chest", 0.72 * 1.80);
}

TEST(MeasureTest, ChestBelowTheArmpitsWhenTheyAreLower) {
  // A person whose armpits lie at 0.70 × stature: the chest comes 25 mm below them.
  const Measurements m = measure(cylinderBody(1.26));
  expectCutAt(m, "chest", 1.26 - 0.025);
  const std::string& method = m.girth_definitions.at("chest").method;
  EXPECT_NE(method.find("below the lower armpit"), std::string::npos) << method;
}

TEST(MeasureTest, LengthsAreStraightLinesBetweenTheJoints) {
  const Measurements m = measure(cylinderBody(1.40));
  EXPECT_NEAR(m.lengths_mm.at("l_upper_arm"), 280, 1e-6);
  EXPECT_NEAR(m.lengths_mm.at("r_hand"), 190, 1e-6);
  EXPECT_NEAR(m.lengths_mm.at("arm_span"), 1820, 1e-6);
  EXPECT_NEAR(m.stature_m, 1.80, 1e-12);
}

TEST(MeasureTest, WaistIsTheNarrowestCutInItsBand) {
  // The torso widens upwards, so the narrowest cut is the band's lowest, 0.56 × stature.
  expectCutAt(measure(cylinderBody(1.40)), "waist", 0.56 * 1.80);
}

TEST(MeasureTest, ChestAboveTheTorsoIsAnError) {
  Body body = cylinderBody(1.40);
  body.torso.erase(body.torso.begin(), body.torso.begin() + 60);  // now tops out at 1.20 m
  EXPECT_THROW(measure(body), ReconError);
}

}  // namespace
}  // namespace bodybooth::recon
