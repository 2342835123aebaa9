// The accuracy report of the whole body (docs/accuracy.md "Whole-body measurements"): the
// booth's varied population (synth::populationShape, people of every build the project's
// constants were not fitted to) through the appliance and the host, every measurement against
// the synthetic body's own exact tape and joints. Per measurement: the mean error, its 95 %
// confidence interval and the ISO 20685-1 allowable error beside it. The table is printed, and
// written to $BODYBOOTH_ACCURACY_TABLE when that is set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "appliance/pipeline/process_capture.hpp"
#include "host/pipeline/reconstruct_scan.hpp"
#include "tests/support/reference_shapes.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::pipeline {
namespace {

namespace fs = std::filesystem;

constexpr unsigned kPeople = 40;

// Student's t quantile for the 95 % two-sided interval (Cornish–Fisher expansion in 1/df:
// within 0.002 of the tables for df ≥ 5).
double t975(double df) {
  const double z = 1.959964;
  return z + (z * z * z + z) / (4 * df) +
         (5 * std::pow(z, 5) + 16 * std::pow(z, 3) + 3 * z) / (96 * df * df);
}

struct Row {
  const char* kind;     // ISO 20685-1's class of the figure
  double allowance_mm;  // its allowable error
  std::vector<double> errors;
};

TEST(PopulationAccuracyTest, WholeBodyMeasurementsAgainstTheExactTape) {
  const fs::path root =
      fs::temp_directory_path() / ("bodybooth-accuracy-" + std::to_string(::getpid()));
  const cv::Size size(1280, 960);
  const std::map<std::string, camera::Camera> cameras = {
      {"front", testing::toCamera(synth::frontCamera(size), "front")},
      {"side", testing::toCamera(synth::sideCamera(size), "side")}};
  // ISO 20685-1:2018, Table 1: heights 4 mm, segment lengths 5 mm, large girths 9 mm, small
  // girths 4 mm.
  std::map<std::string, Row> rows;
  auto row = [&](const std::string& name, const char* kind, double allowance) -> Row& {
    auto [it, fresh] = rows.try_emplace(name, Row{kind, allowance, {}});
    return it->second;
  };
  unsigned failed = 0;
  for (unsigned seed = 1; seed <= kPeople; ++seed) {
    const synth::BodyShape shape = synth::populationShape(seed);
    const fs::path dir = root / std::to_string(seed);
    synth::writeCapture(shape, dir / "capture", size, seed);
    std::vector<scan::StepError> errors;
    const scan::Manifest m =
        processCapture(loadCapture(dir / "capture", errors), dir / "scan", {}, errors);
    const ScanReport r =
        m.ok() ? reconstructScan(dir / "scan", cameras, ReconstructOptions{}) : ScanReport{};
    if (!r.ok) {
      for (const auto& e : m.errors)
        std::printf("  %s: %s\n", e.step.c_str(), e.reason.c_str());
      std::printf("seed %u (%s): not reconstructed: %s\n", seed,
                  synth::describeBuild(shape).c_str(),
                  m.ok() ? r.error.c_str() : "the appliance failed a view");
      ++failed;
      continue;
    }
    const auto& got = r.measurements;
    const auto truth = synth::joints3d(shape, synth::Pose::TPose);
    row("stature", "height", 4)
        .errors.push_back(got.lengths_mm.at("stature") - 1000 * shape.stature);
    // The crotch where there is one: legs apart, no skirt.
    if (shape.feet_apart && !shape.skirt && got.lengths_mm.contains("crotch_height")) {
      row("crotch_height", "height", 4)
          .errors.push_back(got.lengths_mm.at("crotch_height") - 1000 * synth::crotchHeight(shape));
    }
    for (const std::string s : {"l", "r"}) {
      for (const auto& [name, a, b] : {std::tuple{"_upper_leg", "_hip", "_knee"},
                                       std::tuple{"_lower_leg", "_knee", "_ankle"}}) {
        row(s + name, "segment length", 5)
            .errors.push_back(got.lengths_mm.at(s + name) -
                              1000 * (truth.at(s + a) - truth.at(s + b)).norm());
      }
      for (const char* j : {"_hip", "_knee", "_ankle"}) {
        row(s + j + " joint (3D distance)", "joint position", 0)
            .errors.push_back(1000 * (got.joints_m.at(s + j) - truth.at(s + j)).norm());
      }
    }
    // Girths against the exact tape at the height the product reports.
    auto girth = [&](const std::string& name, const char* kind, double allowance, double x_min,
                     double x_max) {
      if (!got.girths.contains(name))
        return;
      const auto& g = got.girths.at(name);
      const double tape = 1000 * synth::tapeGirth(shape, g.height_m, x_min, x_max);
      row(name, kind, allowance).errors.push_back(g.value_mm - tape);
    };
    girth("chest", "large girth", 9, -0.40, 0.40);
    girth("waist", "large girth", 9, -0.40, 0.40);
    girth("hip", "large girth", 9, -0.45, 0.45);
    girth("neck", "small girth", 4, -0.15, 0.15);
    // Each leg on its own, parted at x = 0 as the product parts touching legs; not under a
    // skirt, whose cut is no leg's.
    for (const std::string s : {"l", "r"}) {
      if (shape.skirt)
        break;
      const double lo = s == "l" ? 0.0 : -0.45, hi = s == "l" ? 0.45 : 0.0;
      girth(s + "_thigh", "small girth", 4, lo, hi);
      girth(s + "_knee", "small girth", 4, lo, hi);
      girth(s + "_calf", "small girth", 4, lo, hi);
      girth(s + "_ankle", "small girth", 4, lo, hi);
    }
  }
  fs::remove_all(root);

  std::ostringstream table;
  table << "| measurement | n | mean error (mm) | 95 % CI (mm) | SD (mm) | ISO 20685-1 allowance "
           "| within it |\n|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::pair<double, double>> stats;  // mean, CI half-width
  for (const auto& [name, r] : rows) {
    const double n = static_cast<double>(r.errors.size());
    double mean = 0, var = 0;
    for (double e : r.errors)
      mean += e / n;
    for (double e : r.errors)
      var += (e - mean) * (e - mean) / (n - 1);
    const double half = t975(n - 1) * std::sqrt(var / n);
    stats[name] = {mean, half};
    char line[256];
    if (r.allowance_mm > 0) {
      const bool within = std::abs(mean) + half <= r.allowance_mm;
      std::snprintf(line, sizeof line,
                    "| %s | %.0f | %+.1f | [%+.1f, %+.1f] | %.1f | %.0f mm (%s) | %s |\n",
                    name.c_str(), n, mean, mean - half, mean + half, std::sqrt(var), r.allowance_mm,
                    r.kind, within ? "yes" : "**no**");
    } else {
      std::snprintf(line, sizeof line, "| %s | %.0f | %.1f | [%.1f, %.1f] | %.1f | — | — |\n",
                    name.c_str(), n, mean, mean - half, mean + half, std::sqrt(var));
    }
    table << line;
  }
  std::printf("%u people, %u not reconstructed:\n%s", kPeople, failed, table.str().c_str());
  if (const char* out = std::getenv("BODYBOOTH_ACCURACY_TABLE"))
    std::ofstream(out) << table.str();

  // What it reaches today (docs/accuracy.md): at least 95 % of the population reconstructed
  // (one person's front view fails at the neck after JPEG compression), every leg girth's
  // mean error within 10 mm, the stature's within ISO's 4 mm, the knees within 25 mm.
  EXPECT_LE(failed, kPeople / 20);
  for (const std::string s : {"l_", "r_"}) {
    for (const char* part : {"thigh", "knee", "calf", "ankle"})
      EXPECT_LT(std::abs(stats.at(s + part).first), 10.0) << s << part;
    EXPECT_LT(stats.at(s + "knee joint (3D distance)").first, 25.0) << s;
  }
  EXPECT_LT(std::abs(stats.at("stature").first) + stats.at("stature").second, 4.0);
}

}  // namespace
}  // namespace bodybooth::pipeline
