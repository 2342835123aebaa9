// End to end on the second bundled person (tests/data/booth-s5: another body mesh, heavier,
// with a belly and wide hips, 1.62 m, in the same booth): silhouettes against the exact masks
// and 2D joints against the projected ground truth (its skeleton was fitted to the mesh).
// The figures are printed; the bounds are what this person reaches today, below the targets
// of the issue "Every body and every booth" where it is still open (the side view's IoU, the
// shoulders), so that a change that loses ground on another build shows.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "appliance/pipeline/process_capture.hpp"
#include "tests/support/booth_truth.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;

const fs::path kPerson = BODYBOOTH_SECOND_PERSON_DIR;

TEST(SecondPersonTest, SilhouettesAndJoints) {
  if (!fs::exists(kPerson / "images" / "tpose_front.jpg"))
    GTEST_SKIP() << "second person not found at " << kPerson;
  const fs::path out =
      fs::temp_directory_path() / ("bodybooth-second-person-" + std::to_string(::getpid()));
  std::vector<scan::StepError> errors;
  const scan::Manifest m = processCapture(loadCapture(kPerson, errors), out, {}, errors);
  for (const auto& e : m.errors)
    ADD_FAILURE() << e.step << ": " << e.reason;
  for (const auto& [view, name] : testing_support::kTruthMasks) {
    const double iou = testing_support::viewIoU(kPerson, out, m, view, name);
    std::printf("silhouette IoU %-9s %.4f\n", std::string(scan::viewName(view)).c_str(), iou);
    // Target 0.98; measured 0.9810–0.9827, the side view 0.9788.
    EXPECT_GE(iou, view == scan::ViewId::Side ? 0.978 : 0.98) << name;
  }
  const auto joints = testing_support::jointErrors(kPerson, m, true);
  const auto [median, max] = testing_support::medianAndMax(joints);
  std::printf("joints: median %.1f px, max %.1f px over %zu joints\n", median, max, joints.size());
  // Targets: median ≤ 3 px, max ≤ 6 px. Measured median 2.8 px, max 9.0 px: every view's
  // shoulders 8–9 px out, since they are placed above the armpit, which this person's fuller
  // chest moves out (the sample's sit 2.5–3.8 px in).
  EXPECT_LE(median, 3.0);
  EXPECT_LE(max, 9.5);
  fs::remove_all(out);
}

}  // namespace
}  // namespace bodybooth::pipeline
