// model.glb of the bundled sample (and of the second person), read back by the test's own GLB
// reader and checked by Khronos' glTF-Validator (npm gltf-validator, from .ci/install-deps).
#include "host/export/gltf.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "host/pipeline/reconstruct_scan.hpp"
#include "tests/host/export/sample_body.hpp"
#include "tests/support/processed_sample.hpp"

namespace bodybooth::exporter {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A GLB's two chunks (the specification's §4.4), checked on the way.
struct Glb {
  json doc;
  std::string bin;

  explicit Glb(const std::string& bytes) {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, bytes.data() + at, 4);
      return v;
    };
    if (bytes.size() < 28 || bytes.compare(0, 4, "glTF") != 0 || u32(4) != 2 ||
        u32(8) != bytes.size())
      throw std::runtime_error("not a glTF 2.0 binary of its stated length");
    const uint32_t json_len = u32(12);
    if (bytes.compare(16, 4, "JSON") != 0 || json_len % 4 != 0)
      throw std::runtime_error("the first chunk is not an aligned JSON chunk");
    doc = json::parse(bytes.substr(20, json_len));
    const size_t at = 20 + json_len;
    if (bytes.compare(at + 4, 4, std::string("BIN\0", 4)) != 0)
      throw std::runtime_error("the second chunk is not BIN");
    bin = bytes.substr(at + 8, u32(at));
  }

  // An accessor's floats (FLOAT components only).
  std::vector<float> floats(int accessor) const {
    const json& a = doc["accessors"][accessor];
    const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
    EXPECT_EQ(a["componentType"], 5126);
    const std::map<std::string, size_t> width = {
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    std::vector<float> out(a["count"].get<size_t>() * width.at(a["type"]));
    EXPECT_LE(out.size() * 4, v["byteLength"].get<size_t>());
    std::memcpy(out.data(), bin.data() + v["byteOffset"].get<size_t>(), out.size() * 4);
    return out;
  }

  int node(const std::string& name) const {
    for (size_t i = 0; i < doc["nodes"].size(); ++i)
      if (doc["nodes"][i]["name"] == name)
        return static_cast<int>(i);
    return -1;
  }
};

// Runs the Khronos validator; returns its report when the file has an error or a warning.
std::string validatorFindings(const fs::path& glb) {
  const fs::path script = fs::path(BODYBOOTH_SOURCE_DIR) / "tests/clients/validate_gltf.mjs";
  const fs::path out = glb.string() + ".validator";
  const std::string cmd =
      "node '" + script.string() + "' '" + glb.string() + "' > '" + out.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string text = slurp(out);
  std::printf("%s", text.c_str());
  if (rc == 0)
    return "";
  return text + "(exit status " + std::to_string(rc) +
         "; without node or tests/clients/node_modules, run .ci/install-deps)";
}

class GltfTest : public ::testing::Test {
 protected:
  static const testing::SampleBody& sample() { return testing::sampleBody(); }
};

TEST_F(GltfTest, TheSamplesModelGlbPassesTheKhronosValidator) {
  EXPECT_EQ(validatorFindings(sample().scan_dir / "model.glb"), "");
}

TEST_F(GltfTest, TheSamplesModelGlbIsTheSkinnedBodyInMetresWithItsMeasurements) {
  const std::string bytes = slurp(sample().scan_dir / "model.glb");
  EXPECT_LE(bytes.size(), 6u << 20) << "model.glb must stay within 6 MB";
  const Glb glb(bytes);
  const SkinnedMesh& m = sample().skinned;
  ASSERT_EQ(glb.doc["meshes"].size(), 1u);
  ASSERT_EQ(glb.doc["skins"].size(), 1u);
  const json& prim = glb.doc["meshes"][0]["primitives"][0];
  for (const char* attribute : {"POSITION", "NORMAL", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"}) {
    ASSERT_TRUE(prim["attributes"].contains(attribute)) << attribute;
    EXPECT_EQ(glb.doc["accessors"][prim["attributes"][attribute].get<int>()]["count"],
              m.vertices.size());
  }
  // Positions are the humanoid frame's metres: the soles on the floor, the head at the
  // stature, facing +Z.
  const json& pos = glb.doc["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_NEAR(pos["min"][1].get<double>(), 0.0, 0.010);
  EXPECT_NEAR(pos["max"][1].get<double>(), sample().measurements.lengths_mm.at("stature") / 1000,
              0.010);
  // The skin's joints are the H-Anim joints, each node at its joint's centre, and each
  // inverse bind matrix undoes its joint's rest transform.
  const json& skin = glb.doc["skins"][0];
  ASSERT_EQ(skin["joints"].size(), m.joints.size());
  const std::vector<float> ibm = glb.floats(skin["inverseBindMatrices"].get<int>());
  std::vector<Vec3> global(glb.doc["nodes"].size(), Vec3::Zero());
  std::vector<int> parent(glb.doc["nodes"].size(), -1);
  for (size_t n = 0; n < glb.doc["nodes"].size(); ++n)
    for (const json& c : glb.doc["nodes"][n].value("children", json::array()))
      parent[c.get<size_t>()] = static_cast<int>(n);
  for (size_t n = 0; n < glb.doc["nodes"].size(); ++n) {  // parents come first
    const json& t = glb.doc["nodes"][n].value("translation", json::array({0, 0, 0}));
    global[n] = Vec3(t[0], t[1], t[2]) +
                (parent[n] >= 0 ? global[static_cast<size_t>(parent[n])] : Vec3::Zero());
  }
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const int node = skin["joints"][j];
    EXPECT_EQ(glb.doc["nodes"][node]["name"], m.joints[j].name);
    EXPECT_LT((global[static_cast<size_t>(node)] - m.joints[j].centre).norm(), 1e-6);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(ibm[16 * j + 12 + static_cast<size_t>(c)], -m.joints[j].centre[c], 1e-6);
  }
  for (const char* joint : {"HumanoidRoot", "sacroiliac", "l_hip", "r_knee", "l_ankle", "vl5",
                            "skullbase", "l_shoulder", "r_elbow", "l_wrist"})
    EXPECT_GE(glb.node(joint), 0) << joint;
  // The texture is embedded; the measurements ride along in the scene's extras.
  ASSERT_EQ(glb.doc["images"].size(), 1u);
  EXPECT_EQ(glb.doc["images"][0]["mimeType"], "image/jpeg");
  const json& extras = glb.doc["scenes"][0]["extras"]["measurements"];
  EXPECT_EQ(extras["schema"], "bodybooth.measurements/2");
  EXPECT_NEAR(extras["lengths_mm"]["stature"].get<double>(),
              sample().measurements.lengths_mm.at("stature"), 0.1);
}

TEST_F(GltfTest, AnAnimationRaisesTheArmAndPassesTheValidator) {
  GltfAnimation anim;
  anim.name = "raise";
  anim.times = {0.0, 0.5, 1.0};
  for (double deg : {0.0, 45.0, 90.0}) {
    anim.rotations["l_shoulder"].emplace_back(
        Eigen::AngleAxisd(deg * std::numbers::pi / 180, Vec3::UnitZ()));
  }
  const std::string bytes = writeGlb(sample().skinned, {"raise", "", &anim});
  const fs::path file = sample().scan_dir / "raise.glb";
  std::ofstream(file, std::ios::binary) << bytes;
  EXPECT_EQ(validatorFindings(file), "");
  const Glb glb(bytes);
  ASSERT_EQ(glb.doc["animations"].size(), 1u);
  const json& a = glb.doc["animations"][0];
  ASSERT_EQ(a["channels"].size(), 1u);
  EXPECT_EQ(a["channels"][0]["target"]["node"].get<int>(), glb.node("l_shoulder"));
  EXPECT_EQ(a["channels"][0]["target"]["path"], "rotation");
  const std::vector<float> times = glb.floats(a["samplers"][0]["input"].get<int>());
  EXPECT_EQ(times, (std::vector<float>{0.0f, 0.5f, 1.0f}));
  const std::vector<float> q = glb.floats(a["samplers"][0]["output"].get<int>());
  ASSERT_EQ(q.size(), 12u);
  // 90° about +z, as x, y, z, w.
  EXPECT_NEAR(q[10], std::sin(std::numbers::pi / 4), 1e-6);
  EXPECT_NEAR(q[11], std::cos(std::numbers::pi / 4), 1e-6);
}

TEST_F(GltfTest, AnAnimationThatDoesNotFitTheBodyIsRefused) {
  GltfAnimation anim;
  anim.times = {0.0, 1.0};
  anim.rotations["l_tail"] = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  EXPECT_THROW(writeGlb(sample().skinned, {"x", "", &anim}), std::invalid_argument);
  anim.rotations = {{"l_elbow", {Eigen::Quaterniond::Identity()}}};
  EXPECT_THROW(writeGlb(sample().skinned, {"x", "", &anim}), std::invalid_argument);
  anim.times = {1.0, 0.0};
  anim.rotations = {{"l_elbow", {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()}}};
  EXPECT_THROW(writeGlb(sample().skinned, {"x", "", &anim}), std::invalid_argument);
  EXPECT_THROW(writeGlb(sample().skinned, {"x", "[1, 2]"}), std::invalid_argument);
}

// A person of another build (the bundled second person: heavier, a third camera's shots
// beside): the whole body's model.glb passes the validator too, with every joint weighted.
TEST(SecondPersonGltfTest, TheModelGlbOfAnotherBuildPassesTheKhronosValidator) {
  const fs::path root =
      fs::temp_directory_path() / ("bodybooth-second-person-glb-" + std::to_string(::getpid()));
  fs::remove_all(root);
  const auto processed = testing::processAndCalibrate(BODYBOOTH_SECOND_PERSON_DIR, root);
  const pipeline::ScanReport report =
      pipeline::reconstructScan(processed.scan_dir, processed.cameras, {});
  ASSERT_TRUE(report.ok) << report.error;
  EXPECT_EQ(validatorFindings(processed.scan_dir / "model.glb"), "");
  const Glb glb(slurp(processed.scan_dir / "model.glb"));
  EXPECT_EQ(glb.doc["skins"][0]["joints"].size(), 16u);
  EXPECT_NEAR(glb.doc["scenes"][0]["extras"]["measurements"]["lengths_mm"]["stature"].get<double>(),
              report.measurements.lengths_mm.at("stature"), 0.1);
  fs::remove_all(root);
}

TEST_F(GltfTest, AnUntexturedBodyHasASkinColouredMaterialAndNoImage) {
  const SkinnedMesh plain = buildSkinnedMesh(sample().body, sample().meshes, sample().frame, {});
  const std::string bytes = writeGlb(plain, {"plain", ""});
  const fs::path file = sample().scan_dir / "plain.glb";
  std::ofstream(file, std::ios::binary) << bytes;
  EXPECT_EQ(validatorFindings(file), "");
  const Glb glb(bytes);
  EXPECT_FALSE(glb.doc.contains("images"));
  EXPECT_FALSE(glb.doc["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_0"));
  EXPECT_EQ(glb.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"].size(), 4u);
}

}  // namespace
}  // namespace bodybooth::exporter
