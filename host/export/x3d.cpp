#include "host/export/x3d.hpp"

#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string_view>

#include "host/export/text.hpp"

namespace bodybooth::exporter {
namespace {

using text::appendFixed;
using text::appendInt;

// XML attribute text: the five characters XML reserves escaped.
std::string escaped(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = static_cast<uint32_t>(bytes[i]) << 16 |
                       (i + 1 < bytes.size() ? static_cast<uint32_t>(bytes[i + 1]) << 8 : 0u) |
                       (i + 2 < bytes.size() ? static_cast<uint32_t>(bytes[i + 2]) : 0u);
    out += kAlphabet[n >> 18 & 63];
    out += kAlphabet[n >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

template <typename V>
void appendVectors(std::string& out, const std::vector<V>& values, int n, int decimals) {
  for (size_t i = 0; i < values.size(); ++i) {
    for (int c = 0; c < n; ++c) {
      if (i + static_cast<size_t>(c) > 0)
        out += ' ';
      appendFixed(out, values[i][c], decimals);
    }
  }
}

}  // namespace

std::string writeX3d(const SkinnedMesh& mesh, const X3dInfo& info) {
  std::map<std::string, std::string> segment_of;
  for (const HumanoidJoint& j : loa1Joints())
    segment_of[j.name] = j.segment;
  // Each joint's skin: the vertices it moves and by how much.
  std::vector<std::vector<std::pair<size_t, float>>> skin(mesh.joints.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v)
    for (size_t s = 0; s < 4; ++s)
      if (mesh.weight[v][s] > 0)
        skin[mesh.influence[v][s]].emplace_back(v, mesh.weight[v][s]);

  std::string out;
  // About 120 bytes a vertex (its point, normal, texture point, weights and its triangles'
  // indices) and the atlas' base64: enough that the text never regrows.
  out.reserve(150 * mesh.vertices.size() + (mesh.atlas.total() * 3) / 4 + 64 * 1024);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out +=
      "<X3D profile=\"Immersive\" version=\"4.0\" "
      "xmlns:xsd=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsd:noNamespaceSchemaLocation=\"https://www.web3d.org/specifications/x3d-4.0.xsd\">\n";
  out += "  <head>\n    <component name=\"HAnim\" level=\"1\"/>\n";
  out += "    <meta name=\"title\" content=\"bodybooth " + escaped(info.title) + "\"/>\n";
  out += "    <meta name=\"generator\" content=\"bodybooth\"/>\n";
  for (const std::string& note : info.notes)
    out += "    <meta name=\"description\" content=\"" + escaped(note) + "\"/>\n";
  out += "  </head>\n  <Scene>\n";
  out +=
      "    <!-- metres, +Y up, +Z forwards, +X the subject's left, origin on the floor below "
      "the humanoid root -->\n";
  double top = 0;
  for (const Vec3& p : mesh.vertices)
    top = std::max(top, p.y());
  out += "    <NavigationInfo type='\"EXAMINE\" \"ANY\"'/>\n";
  out += "    <Viewpoint DEF=\"front\" description=\"front\" position=\"0 " +
         text::fixed(0.55 * top) + " 3.3\"/>\n";
  out += "    <Viewpoint DEF=\"side\" description=\"side\" position=\"3.3 " +
         text::fixed(0.55 * top) + " 0\" orientation=\"0 1 0 1.5708\"/>\n";
  out += "    <HAnimHumanoid DEF=\"hanim_humanoid\" name=\"" + escaped("bodybooth_" + info.title) +
         "\" version=\"2.0\" "
         "info='\"humanoidVersion=2.0\" \"usageRestrictions=none\"'>\n";

  // The skeleton: joints nested as H-Anim nests them, each with its segment and its skin.
  std::vector<std::vector<size_t>> children(mesh.joints.size());
  for (size_t j = 0; j < mesh.joints.size(); ++j)
    if (mesh.joints[j].parent >= 0)
      children[static_cast<size_t>(mesh.joints[j].parent)].push_back(j);
  std::vector<std::string> segments;
  auto writeJoint = [&](auto& self, size_t j, int depth, bool root) -> void {
    const SkinJoint& joint = mesh.joints[j];
    const std::string in(static_cast<size_t>(2 * depth), ' ');
    out += in + "<HAnimJoint " + (root ? "containerField=\"skeleton\" " : "") + "DEF=\"hanim_" +
           joint.name + "\" name=\"" + joint.name + "\" center=\"";
    out += text::fixed(joint.centre.x()) + ' ' + text::fixed(joint.centre.y()) + ' ' +
           text::fixed(joint.centre.z()) + '"';
    if (!skin[j].empty()) {
      out += " skinCoordIndex=\"";
      for (size_t k = 0; k < skin[j].size(); ++k) {
        if (k > 0)
          out += ' ';
        appendInt(out, static_cast<long>(skin[j][k].first));
      }
      out += "\" skinCoordWeight=\"";
      for (size_t k = 0; k < skin[j].size(); ++k) {
        if (k > 0)
          out += ' ';
        appendFixed(out, static_cast<double>(skin[j][k].second), 4);
      }
      out += '"';
    }
    out += ">\n";
    if (const std::string& seg = segment_of[joint.name]; !seg.empty()) {
      out += in + "  <HAnimSegment DEF=\"hanim_" + seg + "\" name=\"" + seg + "\"/>\n";
      segments.push_back(seg);
    }
    for (size_t c : children[j])
      self(self, c, depth + 1, false);
    out += in + "</HAnimJoint>\n";
  };
  for (size_t j = 0; j < mesh.joints.size(); ++j)
    if (mesh.joints[j].parent < 0)
      writeJoint(writeJoint, j, 3, true);

  // The skin: one Shape on the humanoid's own coordinates, which the joints move.
  out += "      <Coordinate containerField=\"skinCoord\" DEF=\"hanim_skin_coord\" point=\"";
  appendVectors(out, mesh.vertices, 3, 4);  // 0.1 mm
  out += "\"/>\n      <Normal containerField=\"skinNormal\" DEF=\"hanim_skin_normal\" vector=\"";
  appendVectors(out, mesh.normals, 3, 3);
  out += "\"/>\n      <Shape containerField=\"skin\">\n        <Appearance>\n";
  if (!mesh.atlas.empty()) {
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", mesh.atlas, jpeg, {cv::IMWRITE_JPEG_QUALITY, info.jpeg_quality}))
      throw std::runtime_error("X3D: the texture atlas could not be encoded");
    // A white material: X3D multiplies the texture by the diffuse colour.
    out += "          <Material diffuseColor=\"1 1 1\"/>\n";
    out += "          <ImageTexture url='\"data:image/jpeg;base64,";
    out += base64(jpeg);
    out += "\"' repeatS=\"false\" repeatT=\"false\"/>\n";
  } else {
    out += "          <Material diffuseColor=\"0.80 0.64 0.55\"/>\n";
  }
  out += "        </Appearance>\n";
  out +=
      "        <IndexedFaceSet solid=\"true\" ccw=\"true\" normalPerVertex=\"true\" "
      "coordIndex=\"";
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (t > 0)
      out += ' ';
    for (int c = 0; c < 3; ++c) {
      appendInt(out, mesh.triangles[t][c]);
      out += ' ';
    }
    out += "-1";
  }
  out +=
      "\">\n          <Coordinate USE=\"hanim_skin_coord\"/>\n"
      "          <Normal USE=\"hanim_skin_normal\"/>\n";
  if (!mesh.uv.empty()) {
    // X3D's texture origin is the image's bottom-left corner, glTF's its top-left.
    std::vector<Vec2> st(mesh.uv.size());
    for (size_t v = 0; v < st.size(); ++v)
      st[v] = {mesh.uv[v].x(), 1 - mesh.uv[v].y()};
    out += "          <TextureCoordinate point=\"";
    appendVectors(out, st, 2, 5);
    out += "\"/>\n";
  }
  out += "        </IndexedFaceSet>\n      </Shape>\n";
  for (const SkinJoint& j : mesh.joints)
    out += "      <HAnimJoint containerField=\"joints\" USE=\"hanim_" + j.name + "\"/>\n";
  for (const std::string& seg : segments)
    out += "      <HAnimSegment containerField=\"segments\" USE=\"hanim_" + seg + "\"/>\n";
  out += "    </HAnimHumanoid>\n  </Scene>\n</X3D>\n";
  return out;
}

}  // namespace bodybooth::exporter
