#include "host/export/vrml.hpp"

#include <functional>
#include <map>
#include <string_view>

#include "host/export/text.hpp"

namespace bodybooth::exporter {
namespace {

using text::appendFixed;
using text::appendInt;

std::string num(double v, int decimals = 5) {
  return text::fixed(v, decimals);
}
std::string vec(const Vec3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

// Appends each piece in turn.
template <typename... Pieces>
void put(std::string& out, const Pieces&... pieces) {
  (out.append(std::string_view(pieces)), ...);
}

// Appends each line of `lines` (each ending in '\n') after `indent`.
void putLines(std::string& out, const std::string& indent, std::string_view lines) {
  while (!lines.empty()) {
    const size_t end = lines.find('\n') + 1;
    put(out, indent, lines.substr(0, end));
    lines.remove_prefix(end);
  }
}

// Appends vectors of `n` components, `per_line` to a line, each line indented by `indent`.
template <typename V>
void appendArray(std::string& out, const std::vector<V>& values, int n, int decimals, int per_line,
                 const std::string& indent) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (i % static_cast<size_t>(per_line) == 0)
      out += indent;
    for (int c = 0; c < n; ++c) {
      appendFixed(out, values[i][c], decimals);
      out += c + 1 < n ? ' ' : ',';
    }
    out += (i + 1) % static_cast<size_t>(per_line) == 0 || i + 1 == values.size() ? '\n' : ' ';
  }
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\';
    out += c;
  }
  return out + "\"";
}

constexpr const char* kProtos = R"(PROTO Joint [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         []
  exposedField MFFloat    llimit           []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFFloat    stiffness        [ 0 0 0 ]
  exposedField SFVec3f    translation      0 0 0
  exposedField MFFloat    ulimit           []
] {
  Transform {
    children         IS children
    translation      IS translation
    rotation         IS rotation
    scale            IS scale
    scaleOrientation IS scaleOrientation
    center           IS center
  }
}

PROTO Segment [
  field        SFVec3f  bboxCenter       0 0 0
  field        SFVec3f  bboxSize         -1 -1 -1
  exposedField SFVec3f  centerOfMass     0 0 0
  exposedField MFNode   children         []
  exposedField SFNode   coord            NULL
  exposedField MFNode   displacers       []
  exposedField SFFloat  mass             0
  exposedField MFFloat  momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ]
  exposedField SFString name             ""
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
] {
  Group {
    addChildren    IS addChildren
    bboxCenter     IS bboxCenter
    bboxSize       IS bboxSize
    children       IS children
    removeChildren IS removeChildren
  }
}

PROTO Humanoid [
  field        SFVec3f    bboxCenter       0 0 0
  field        SFVec3f    bboxSize         -1 -1 -1
  exposedField SFVec3f    center           0 0 0
  exposedField MFString   info             []
  exposedField MFNode     joints           []
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode     segments         []
  exposedField MFNode     sites            []
  exposedField SFVec3f    translation      0 0 0
  exposedField SFString   version          "1.1"
  exposedField MFNode     viewpoints       []
  exposedField MFNode     humanoidBody     []
] {
  Transform {
    bboxCenter       IS bboxCenter
    bboxSize         IS bboxSize
    center           IS center
    rotation         IS rotation
    scale            IS scale
    scaleOrientation IS scaleOrientation
    translation      IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
    ]
  }
}
)";

}  // namespace

Vec3 segmentOrigin(const recon::Body& body, const HumanoidFrame& frame,
                   const std::string& segment) {
  static const std::map<std::string, std::string> kOrigin = {
      {"skull", "head_top"},     {"l5", "skullbase"},      {"pelvis", "skullbase"},
      {"l_hand", "l_fingertip"}, {"l_forearm", "l_wrist"}, {"l_upperarm", "l_elbow"},
      {"r_hand", "r_fingertip"}, {"r_forearm", "r_wrist"}, {"r_upperarm", "r_elbow"},
      {"l_thigh", "l_knee"},     {"l_calf", "l_ankle"},    {"l_hindfoot", "l_ankle"},
      {"r_thigh", "r_knee"},     {"r_calf", "r_ankle"},    {"r_hindfoot", "r_ankle"}};
  const auto it = kOrigin.find(segment);
  if (it == kOrigin.end())
    return Vec3::Zero();
  return frame.toHumanoid(body.joints.at(it->second));
}

std::string writeVrml(const recon::Body& body, const std::vector<Mesh>& meshes,
                      const HumanoidFrame& frame, const VrmlInfo& info) {
  std::map<std::string, const HumanoidJoint*> joints;
  std::map<std::string, std::vector<std::string>> children;
  for (const HumanoidJoint& j : loa1Joints()) {
    joints[j.name] = &j;
    if (!j.parent.empty())
      children[j.parent].push_back(j.name);
  }
  std::map<std::string, const Mesh*> by_segment;
  size_t bytes = 64 * 1024;  // the header and the hierarchy's text
  for (const Mesh& m : meshes) {
    by_segment[m.segment] = &m;
    // About 30 bytes per indented coordinate or normal, 20 per texture coordinate and 32 per
    // triangle's indices: 1.15 times the sample's 4.35 MB model, so the text never regrows.
    bytes += 60 * m.vertices.size() + 20 * m.uv.size() + 32 * m.triangles.size();
  }

  std::string out;
  out.reserve(bytes);
  put(out, "#VRML V2.0 utf8\n",
      "# bodybooth body model: H-Anim 1.1 humanoid, metres, +Y up, +Z forwards, +X the\n"
      "# subject's left, origin on the floor below the humanoid root.\n\n",
      kProtos, "\n");
  put(out, "WorldInfo {\n  title ", quoted("bodybooth " + info.title), "\n  info [\n");
  for (const std::string& note : info.notes)
    put(out, "    ", quoted(note), "\n");
  put(out, "  ]\n}\n");
  const Vec3 head = frame.toHumanoid(body.joints.at("head_top"));
  put(out, "NavigationInfo { type [ \"EXAMINE\" \"ANY\" ] }\n");
  // DEF names: browsers pick a viewpoint by name (view3dscene --viewpoint side).
  put(out, "DEF front Viewpoint { description \"front\" position ", num(0), " ",
      num(0.55 * head.y()), " ", num(3.3), " }\n");
  put(out, "DEF side Viewpoint { description \"side\" position ", num(3.3), " ",
      num(0.55 * head.y()), " ", num(0), " orientation 0 1 0 1.5708 }\n\n");

  put(out, "DEF hanim_humanoid Humanoid {\n  name ", quoted("bodybooth_" + info.title), "\n");
  put(out, "  version \"1.1\"\n  info [ \"humanoidVersion=1.1\" \"usageRestrictions=none\" ]\n");
  put(out, "  humanoidBody [\n");
  std::vector<std::string> joint_order, segment_order;
  auto indent = [](int depth) { return std::string(static_cast<size_t>(2 * depth), ' '); };
  std::function<void(const std::string&, int)> writeJoint = [&](const std::string& name,
                                                                int depth) {
    const HumanoidJoint& j = *joints.at(name);
    joint_order.push_back(name);
    const std::string in = indent(depth);
    put(out, in, "DEF hanim_", name, " Joint {\n");
    put(out, in, "  name ", quoted(name), "\n");
    put(out, in, "  center ", vec(frame.toHumanoid(body.joints.at(j.centre))), "\n");
    put(out, in, "  children [\n");
    if (const auto it = by_segment.find(j.segment); it != by_segment.end()) {
      const std::string& seg = j.segment;
      const Mesh& m = *it->second;
      segment_order.push_back(seg);
      const Vec3 origin = segmentOrigin(body, frame, seg);
      const std::string s = indent(depth + 2);
      const std::string rows = s + "              ";
      put(out, s, "DEF hanim_", seg, " Segment {\n");
      put(out, s, "  name ", quoted(seg), "\n");
      putLines(out, s,
               "  children [\n"
               "    Transform {\n");
      put(out, s, "      translation ", vec(origin), "\n");
      putLines(out, s,
               "      children [\n"
               "        Shape {\n"
               "          appearance Appearance {\n");
      // A textured segment's material is white: browsers that multiply the texture by the
      // diffuse colour (X3D's rule) then show it as those that replace it (VRML97's).
      if (const auto tex = info.textures.find(seg); tex != info.textures.end()) {
        put(out, s, "            material Material { diffuseColor 1 1 1 }\n");
        put(out, s, "            texture ImageTexture { url ", quoted(tex->second),
            " repeatS FALSE repeatT FALSE }\n");
      } else {
        put(out, s, "            material Material { diffuseColor 0.80 0.64 0.55 }\n");
      }
      putLines(out, s,
               "          }\n"
               "          geometry IndexedFaceSet {\n"
               "            solid TRUE\n"
               "            ccw TRUE\n"
               "            creaseAngle 1.2\n"
               "            coord Coordinate { point [\n");
      std::vector<Vec3> local(m.vertices.size());
      for (size_t i = 0; i < local.size(); ++i)
        local[i] = m.vertices[i] - origin;
      // 0.1 mm: far below what two cameras at 3 m resolve.
      appendArray(out, local, 3, 4, 4, rows);
      putLines(out, s,
               "            ] }\n"
               "            normal Normal { vector [\n");
      appendArray(out, m.normals, 3, 3, 4, rows);
      putLines(out, s,
               "            ] }\n"
               "            normalPerVertex TRUE\n"
               "            texCoord TextureCoordinate { point [\n");
      appendArray(out, m.uv, 2, 4, 6, rows);
      putLines(out, s,
               "            ] }\n"
               "            coordIndex [\n");
      for (size_t i = 0; i < m.triangles.size(); ++i) {
        if (i % 6 == 0)
          out += rows;
        for (int c = 0; c < 3; ++c) {
          appendInt(out, m.triangles[i][c]);
          out += ' ';
        }
        out += (i + 1) % 6 == 0 || i + 1 == m.triangles.size() ? "-1,\n" : "-1, ";
      }
      putLines(out, s,
               "            ]\n"
               "          }\n"
               "        }\n"
               "      ]\n"
               "    }\n"
               "  ]\n"
               "}\n");
    }
    for (const std::string& child : children[name]) {
      // A scan without the legs' joints (from before the whole body) has no legs.
      if (body.joints.contains(joints.at(child)->centre))
        writeJoint(child, depth + 2);
    }
    put(out, in, "  ]\n");
    put(out, in, "}\n");
  };
  writeJoint("HumanoidRoot", 2);
  put(out, "  ]\n");
  put(out, "  joints [");
  for (const std::string& j : joint_order)
    put(out, " USE hanim_", j);
  put(out, " ]\n  segments [");
  for (const std::string& seg : segment_order)
    put(out, " USE hanim_", seg);
  put(out, " ]\n}\n");
  return out;
}

}  // namespace bodybooth::exporter
