#include "host/export/gltf.hpp"

#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace bodybooth::exporter {
namespace {

using json = nlohmann::ordered_json;

// glTF's enumerations (the specification's §5 tables).
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// The binary chunk and the JSON's buffer views and accessors that describe it.
class Bin {
 public:
  explicit Bin(json& doc) : doc_(doc) {
    doc_["bufferViews"] = json::array();
    doc_["accessors"] = json::array();
  }

  // Appends `bytes` as one buffer view (4-byte aligned); returns its index.
  int view(const void* data, size_t bytes, int target = 0) {
    while (bytes_.size() % 4 != 0)
      bytes_.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bytes_.size()}, {"byteLength", bytes}};
    if (target != 0)
      v["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    doc_["bufferViews"].push_back(v);
    return static_cast<int>(doc_["bufferViews"].size()) - 1;
  }

  // One accessor over a new view of `values` (components of `components` each).
  template <typename T>
  int accessor(const std::vector<T>& values, int components, int component_type, const char* type,
               int target = 0, bool bounds = false) {
    const size_t count = values.size() / static_cast<size_t>(components);
    json a = {{"bufferView", view(values.data(), values.size() * sizeof(T), target)},
              {"componentType", component_type},
              {"count", count},
              {"type", type}};
    if (bounds) {
      std::vector<double> lo(static_cast<size_t>(components), std::numeric_limits<double>::max());
      std::vector<double> hi(static_cast<size_t>(components), -std::numeric_limits<double>::max());
      for (size_t i = 0; i < values.size(); ++i) {
        const size_t c = i % static_cast<size_t>(components);
        lo[c] = std::min(lo[c], static_cast<double>(values[i]));
        hi[c] = std::max(hi[c], static_cast<double>(values[i]));
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    doc_["accessors"].push_back(a);
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }

  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  json& doc_;
  std::vector<uint8_t> bytes_;
};

void appendU32(std::string& out, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // glTF is little-endian, as every machine the product runs on
  out.append(b, 4);
}

}  // namespace

std::string writeGlb(const SkinnedMesh& mesh, const GltfInfo& info) {
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "bodybooth"}};
  Bin bin(doc);

  // Nodes: the joints first (H-Anim's names, translations from their parents), the mesh last.
  json nodes = json::array();
  std::vector<std::vector<int>> children(mesh.joints.size());
  for (size_t j = 0; j < mesh.joints.size(); ++j) {
    const SkinJoint& joint = mesh.joints[j];
    const Vec3 t = joint.parent < 0
                       ? joint.centre
                       : Vec3(joint.centre - mesh.joints[static_cast<size_t>(joint.parent)].centre);
    nodes.push_back({{"name", joint.name}, {"translation", {t.x(), t.y(), t.z()}}});
    if (joint.parent >= 0)
      children[static_cast<size_t>(joint.parent)].push_back(static_cast<int>(j));
  }
  for (size_t j = 0; j < mesh.joints.size(); ++j) {
    if (!children[j].empty())
      nodes[j]["children"] = children[j];
  }
  const int mesh_node = static_cast<int>(mesh.joints.size());
  nodes.push_back({{"name", info.title.empty() ? "body" : info.title}, {"mesh", 0}, {"skin", 0}});

  // The vertex data, as float32 (glTF's only choice for positions of this precision).
  std::vector<float> positions, normals, uvs, weights;
  std::vector<uint8_t> joints;
  positions.reserve(3 * mesh.vertices.size());
  normals.reserve(3 * mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    for (int c = 0; c < 3; ++c)
      positions.push_back(static_cast<float>(mesh.vertices[v][c]));
    Eigen::Vector3f n = mesh.normals[v].cast<float>();
    n.normalize();
    normals.insert(normals.end(), {n.x(), n.y(), n.z()});
    joints.insert(joints.end(), mesh.influence[v].begin(), mesh.influence[v].end());
    weights.insert(weights.end(), mesh.weight[v].begin(), mesh.weight[v].end());
  }
  for (const Vec2& uv : mesh.uv) {
    uvs.push_back(static_cast<float>(uv.x()));
    uvs.push_back(static_cast<float>(uv.y()));
  }
  json attributes = {{"POSITION", bin.accessor(positions, 3, kFloat, "VEC3", kArrayBuffer, true)},
                     {"NORMAL", bin.accessor(normals, 3, kFloat, "VEC3", kArrayBuffer)}};
  if (!uvs.empty())
    attributes["TEXCOORD_0"] = bin.accessor(uvs, 2, kFloat, "VEC2", kArrayBuffer);
  attributes["JOINTS_0"] = bin.accessor(joints, 4, kUnsignedByte, "VEC4", kArrayBuffer);
  attributes["WEIGHTS_0"] = bin.accessor(weights, 4, kFloat, "VEC4", kArrayBuffer);
  int indices = 0;
  if (mesh.vertices.size() <= std::numeric_limits<uint16_t>::max()) {
    std::vector<uint16_t> idx;
    for (const auto& t : mesh.triangles)
      idx.insert(idx.end(), {static_cast<uint16_t>(t[0]), static_cast<uint16_t>(t[1]),
                             static_cast<uint16_t>(t[2])});
    indices = bin.accessor(idx, 1, kUnsignedShort, "SCALAR", kElementArrayBuffer);
  } else {
    std::vector<uint32_t> idx;
    for (const auto& t : mesh.triangles)
      idx.insert(idx.end(), {static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]),
                             static_cast<uint32_t>(t[2])});
    indices = bin.accessor(idx, 1, kUnsignedInt, "SCALAR", kElementArrayBuffer);
  }

  // The material: the atlas as base colour, unlit by nothing else (the photographs carry the
  // booth's light already); untextured, a skin tone.
  json material = {{"name", "skin"}, {"doubleSided", false}};
  if (!mesh.atlas.empty()) {
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", mesh.atlas, jpeg, {cv::IMWRITE_JPEG_QUALITY, info.jpeg_quality}))
      throw std::runtime_error("glTF: the texture atlas could not be encoded");
    doc["images"] = {
        {{"bufferView", bin.view(jpeg.data(), jpeg.size())}, {"mimeType", "image/jpeg"}}};
    doc["samplers"] = {
        {{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}};
    doc["textures"] = {{{"sampler", 0}, {"source", 0}}};
    material["pbrMetallicRoughness"] = {
        {"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}};
  } else {
    material["pbrMetallicRoughness"] = {{"baseColorFactor", {0.80, 0.64, 0.55, 1.0}},
                                        {"metallicFactor", 0.0},
                                        {"roughnessFactor", 1.0}};
  }
  doc["materials"] = {material};
  doc["meshes"] = {
      {{"name", info.title.empty() ? "body" : info.title},
       {"primitives", {{{"attributes", attributes}, {"indices", indices}, {"material", 0}}}}}};

  // The skin: inverse bind matrices undo each joint's rest position (column-major).
  std::vector<float> ibm;
  std::vector<int> joint_nodes;
  for (size_t j = 0; j < mesh.joints.size(); ++j) {
    const Vec3& c = mesh.joints[j].centre;
    const float m[16] = {1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         static_cast<float>(-c.x()),
                         static_cast<float>(-c.y()),
                         static_cast<float>(-c.z()),
                         1};
    ibm.insert(ibm.end(), m, m + 16);
    joint_nodes.push_back(static_cast<int>(j));
  }
  doc["skins"] = {{{"name", "hanim_humanoid"},
                   {"inverseBindMatrices", bin.accessor(ibm, 16, kFloat, "MAT4")},
                   {"joints", joint_nodes},
                   {"skeleton", 0}}};

  if (const GltfAnimation* anim = info.animation) {
    for (size_t i = 1; i < anim->times.size(); ++i) {
      if (!(anim->times[i] > anim->times[i - 1]))
        throw std::invalid_argument("glTF animation: its times do not increase at key " +
                                    std::to_string(i));
    }
    std::vector<float> times(anim->times.begin(), anim->times.end());
    const int input = bin.accessor(times, 1, kFloat, "SCALAR", 0, true);
    json samplers = json::array(), channels = json::array();
    for (const auto& [name, track] : anim->rotations) {
      int node = -1;
      for (size_t j = 0; j < mesh.joints.size(); ++j)
        node = mesh.joints[j].name == name ? static_cast<int>(j) : node;
      if (node < 0)
        throw std::invalid_argument("glTF animation: the humanoid has no joint \"" + name + "\"");
      if (track.size() != anim->times.size())
        throw std::invalid_argument("glTF animation: joint " + name + " has " +
                                    std::to_string(track.size()) + " rotations for " +
                                    std::to_string(anim->times.size()) + " times");
      std::vector<float> q;
      for (const Eigen::Quaterniond& r : track) {
        const Eigen::Quaternionf f = r.normalized().cast<float>();
        q.insert(q.end(), {f.x(), f.y(), f.z(), f.w()});  // glTF's order: x, y, z, w
      }
      samplers.push_back({{"input", input},
                          {"interpolation", "LINEAR"},
                          {"output", bin.accessor(q, 4, kFloat, "VEC4")}});
      channels.push_back(
          {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", "rotation"}}}});
    }
    doc["animations"] = {{{"name", anim->name}, {"samplers", samplers}, {"channels", channels}}};
  }

  doc["nodes"] = nodes;
  json scene = {{"name", info.title}, {"nodes", {0, mesh_node}}};
  if (!info.extras_json.empty()) {
    const json extras = json::parse(info.extras_json, nullptr, false);
    if (!extras.is_object())
      throw std::invalid_argument("glTF: the extras are not a JSON object");
    scene["extras"] = extras;
  }
  if (info.world != nullptr) {
    const Eigen::Matrix3d& r = info.world->r;
    const Vec3& o = info.world->origin;
    scene["extras"]["world_from_humanoid"] = {r(0, 0), r(1, 0), r(2, 0), 0.0,     r(0, 1), r(1, 1),
                                              r(2, 1), 0.0,     r(0, 2), r(1, 2), r(2, 2), 0.0,
                                              o.x(),   o.y(),   o.z(),   1.0};
  }
  doc["scenes"] = {scene};
  doc["scene"] = 0;
  std::vector<uint8_t>& data = bin.bytes();
  while (data.size() % 4 != 0)
    data.push_back(0);
  doc["buffers"] = {{{"byteLength", data.size()}}};

  std::string text = doc.dump();
  while (text.size() % 4 != 0)
    text += ' ';  // the JSON chunk is padded with spaces, the binary one with zeros
  std::string out;
  const size_t total = 12 + 8 + text.size() + 8 + data.size();
  out.reserve(total);
  out += "glTF";
  appendU32(out, 2);
  appendU32(out, static_cast<uint32_t>(total));
  appendU32(out, static_cast<uint32_t>(text.size()));
  out += "JSON";
  out += text;
  appendU32(out, static_cast<uint32_t>(data.size()));
  out += std::string("BIN\0", 4);
  out.append(reinterpret_cast<const char*>(data.data()), data.size());
  return out;
}

}  // namespace bodybooth::exporter
