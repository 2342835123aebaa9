#include "common/scan/manifest.hpp"

#include <gtest/gtest.h>

#include <clocale>
#include <random>

namespace bodybooth::scan {
namespace {

Manifest sampleManifest() {
  Manifest m;
  m.scan_id = newScanId();
  m.appliance_id = "booth-7";
  m.calibration_id = "cal-2026-12-01";
  m.config_digest = "sha256:abc";
  m.created_utc = "2026-12-14T12:00:00Z";
  m.skew_ms = 0.25;
  View front;
  front.camera = "front";
  front.size = {1280, 960};
  front.mask = "front_mask.png";
  front.overlay = "front_overlay.png";
  front.joints["l_shoulder"] = {693.75, 463.5};
  front.joints["head_top"] = {641.5, 354.0};
  front.cut_row = 638;
  front.floor_row = 892;
  front.joints["l_knee"] = {684.0, 722.8};
  front.quality = {"no_leg_gap"};
  front.light_drift = LightDrift{{1.036, 0.996, 0.946}, 0.89};
  m.views[ViewId::Front] = front;
  View joint;
  joint.camera = "front";
  joint.size = {1280, 960};
  joint.error = StepError{"joint view: arm corners", "no elbow corner"};
  m.views[ViewId::Joint] = joint;
  m.body["l_upper_arm_px"] = 74.4;
  m.errors.push_back(*joint.error);
  return m;
}

TEST(ManifestTest, RoundTripsThroughJson) {
  const Manifest m = sampleManifest();
  EXPECT_EQ(manifestFromJson(toJson(m), "test"), m);
}

TEST(ManifestTest, WritesTheContractFields) {
  const std::string text = toJson(sampleManifest());
  for (const char* field : {"\"schema\": \"bodybooth.scan/1\"", "\"scan_id\"", "\"views\"",
                            "\"front\"", "\"camera\"", "\"size\"", "\"mask\"", "\"joints\""}) {
    EXPECT_NE(text.find(field), std::string::npos) << field;
  }
}

TEST(ManifestTest, NumbersUseADotWhateverTheLocale) {
  const char* old = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = old ? old : "C";
  if (!std::setlocale(LC_NUMERIC, "de_DE.UTF-8") && !std::setlocale(LC_NUMERIC, "fr_FR.UTF-8")) {
    GTEST_SKIP() << "no comma-decimal locale installed";
  }
  const std::string text = toJson(sampleManifest());
  std::setlocale(LC_NUMERIC, saved.c_str());
  EXPECT_NE(text.find("693.75"), std::string::npos);
}

TEST(ManifestTest, UuidsAreVersion4AndUnique) {
  const std::string a = newScanId();
  EXPECT_TRUE(isUuid(a));
  EXPECT_EQ(a[14], '4');
  EXPECT_NE(a, newScanId());
  EXPECT_FALSE(isUuid("not-a-uuid"));
}

void expectRejected(const std::string& text, const std::string& fragment) {
  try {
    manifestFromJson(text, "scan/manifest.json");
    FAIL() << "accepted: " << text;
  } catch (const ScanFormatError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("scan/manifest.json"), std::string::npos) << e.what();
  }
}

TEST(ManifestTest, RejectsForeignNewerAndMalformedManifests) {
  const std::string id = newScanId();
  expectRejected("{", "not valid JSON");
  expectRejected(R"({"schema": "bodybooth.scan/1", "skew_ms": 1e4041})", "not valid JSON");
  expectRejected("[1,2]", "expected a JSON object");
  expectRejected(R"({"type": "FeatureCollection"})", "no 'schema' field");
  expectRejected(R"({"schema": "geojson/1"})", "not a bodybooth scan manifest");
  expectRejected(R"({"schema": "bodybooth.scan/7", "scan_id": ")" + id + R"(", "views": {}})",
                 "newer than this build reads");
  expectRejected(R"({"schema": "bodybooth.scan/x"})", "no valid version");
  expectRejected(R"({"schema": "bodybooth.scan/1", "scan_id": "42", "views": {}})",
                 "is not a UUID");
  expectRejected(R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id + R"("})",
                 "missing field 'views'");
  expectRejected(
      R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id + R"(", "views": {"top": {}}})",
      "views.top: unknown view");
  expectRejected(R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id +
                     R"(", "views": {"front": {"camera": "front", "size": [0, 960]}}})",
                 "views.front.size[0]");
  expectRejected(R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id +
                     R"(", "views": {"front": {"camera": "front", "size": [1280, 960],
                     "joints": {"l_elbow": [1]}}}})",
                 "views.front.joints.l_elbow");
  expectRejected(R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id +
                     R"(", "views": {"front": {"camera": "front", "size": [1280, 960],
                     "mask": "../../etc/passwd"}}})",
                 "not a plain file name");
  const std::string front = R"({"schema": "bodybooth.scan/1", "scan_id": ")" + id +
                            R"(", "views": {"front": {"camera": "front", "size": [1280, 960], )";
  expectRejected(front + R"("light_drift": {"gain_rgb": [1, 1], "agreement": 1}}}})",
                 "views.front.light_drift.gain_rgb");
  expectRejected(front + R"("light_drift": {"gain_rgb": [1, 0, 1], "agreement": 1}}}})",
                 "views.front.light_drift.gain_rgb[1]");
  expectRejected(front + R"("light_drift": {"gain_rgb": [1, 1, 1], "agreement": 1.5}}}})",
                 "views.front.light_drift.agreement");
  expectRejected(front + R"("light_drift": {"gain_rgb": [1, 1, 1]}}}})", "views.front.light_drift");
  expectRejected(front + R"("floor_row": 960}}})", "views.front.floor_row: not a row");
}

// Randomised corruption: every mutation of a valid manifest is either read back or rejected
// with ScanFormatError — never a crash or another exception.
TEST(ManifestTest, CorruptedManifestsAreRejectedCleanly) {
  Manifest m = sampleManifest();
  m.scan_id = "0f8fad5b-d9cb-469f-a165-70867728950e";  // the same cases every run
  const std::string good = toJson(m);
  std::mt19937 rng(7);
  const std::string alphabet = "{}[]\":,0123456789.-eE truefalsnul\\";
  int rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t pos = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[pos] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.erase(pos, 1 + rng() % 8);
          break;
        default:
          text.insert(pos, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
      if (text.empty())
        text = "x";
    }
    try {
      manifestFromJson(text, "fuzz");
    } catch (const ScanFormatError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 1000);
}

}  // namespace
}  // namespace bodybooth::scan
