#include "host/export/vrml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <sstream>

namespace bodybooth::exporter {
namespace {

// Appends `v` with `decimals` places (no "-0.000"), as a scaled integer: exact rounding
// to the last place, and several times faster than formatting a double (the big arrays of
// a model are most of its bytes).
void append(std::string& out, double v, int decimals) {
  static constexpr int64_t kScale[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
  const int64_t scale = kScale[std::clamp(decimals, 0, 6)];
  const int64_t q = std::llround(v * static_cast<double>(scale));
  const uint64_t mag = static_cast<uint64_t>(q < 0 ? -q : q);
  if (q < 0)
    out += '-';
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, mag / static_cast<uint64_t>(scale));
  out.append(buf, static_cast<size_t>(r.ptr - buf));
  if (decimals <= 0)
    return;
  out += '.';
  uint64_t frac = mag % static_cast<uint64_t>(scale);
  char digits[8];
  for (int i = decimals - 1; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + frac % 10);
    frac /= 10;
  }
  out.append(digits, static_cast<size_t>(decimals));
}

// Locale-independent fixed-point numbers.
std::string num(double v, int decimals = 5) {
  std::string s;
  append(s, v, decimals);
  return s;
}
std::string vec(const Vec3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

// Vectors of `n` components, `per_line` to a line, each line indented by `indent`.
template <typename V>
std::string array(const std::vector<V>& values, int n, int decimals, int per_line,
                  const std::string& indent) {
  std::string out;
  out.reserve(values.size() * static_cast<size_t>(n) * (static_cast<size_t>(decimals) + 4));
  for (size_t i = 0; i < values.size(); ++i) {
    if (i % static_cast<size_t>(per_line) == 0)
      out += indent;
    for (int c = 0; c < n; ++c) {
      append(out, values[i][c], decimals);
      out += c + 1 < n ? ' ' : ',';
    }
    out += (i + 1) % static_cast<size_t>(per_line) == 0 || i + 1 == values.size() ? '\n' : ' ';
  }
  return out;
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

struct JointNode {
  std::string name;
  std::string centre_of;  // body.joints key
  std::vector<std::string> segments;
  std::vector<std::string> children;
};

}  // namespace

Vec3 segmentOrigin(const recon::Body& body, const HumanoidFrame& frame,
                   const std::string& segment) {
  static const std::map<std::string, std::string> kOrigin = {
      {"skull", "head_top"},     {"l5", "skullbase"},      {"pelvis", "skullbase"},
      {"l_hand", "l_fingertip"}, {"l_forearm", "l_wrist"}, {"l_upperarm", "l_elbow"},
      {"r_hand", "r_fingertip"}, {"r_forearm", "r_wrist"}, {"r_upperarm", "r_elbow"}};
  const auto it = kOrigin.find(segment);
  if (it == kOrigin.end())
    return Vec3::Zero();
  return frame.toHumanoid(body.joints.at(it->second));
}

std::string writeVrml(const recon::Body& body, const std::vector<Mesh>& meshes,
                      const HumanoidFrame& frame, const VrmlInfo& info) {
  const std::map<std::string, JointNode> joints = {
      {"HumanoidRoot", {"HumanoidRoot", "HumanoidRoot", {}, {"sacroiliac", "vl5"}}},
      {"sacroiliac", {"sacroiliac", "HumanoidRoot", {"pelvis"}, {}}},
      {"vl5", {"vl5", "vl5", {"l5"}, {"skullbase", "l_shoulder", "r_shoulder"}}},
      {"skullbase", {"skullbase", "skullbase", {"skull"}, {}}},
      {"l_shoulder", {"l_shoulder", "l_shoulder", {"l_upperarm"}, {"l_elbow"}}},
      {"l_elbow", {"l_elbow", "l_elbow", {"l_forearm"}, {"l_wrist"}}},
      {"l_wrist", {"l_wrist", "l_wrist", {"l_hand"}, {}}},
      {"r_shoulder", {"r_shoulder", "r_shoulder", {"r_upperarm"}, {"r_elbow"}}},
      {"r_elbow", {"r_elbow", "r_elbow", {"r_forearm"}, {"r_wrist"}}},
      {"r_wrist", {"r_wrist", "r_wrist", {"r_hand"}, {}}},
  };
  std::map<std::string, const Mesh*> by_segment;
  for (const Mesh& m : meshes)
    by_segment[m.segment] = &m;

  std::ostringstream out;
  out << "#VRML V2.0 utf8\n";
  out << "# bodybooth body model: H-Anim 1.1 humanoid, metres, +Y up, +Z forwards, +X the\n"
         "# subject's left, origin on the floor below the humanoid root.\n\n";
  out << kProtos << "\n";
  out << "WorldInfo {\n  title " << quoted("bodybooth " + info.title) << "\n  info [\n";
  for (const std::string& note : info.notes)
    out << "    " << quoted(note) << "\n";
  out << "  ]\n}\n";
  const Vec3 head = frame.toHumanoid(body.joints.at("head_top"));
  out << "NavigationInfo { type [ \"EXAMINE\" \"ANY\" ] }\n";
  out << "Viewpoint { description \"front\" position " << num(0) << " " << num(0.55 * head.y())
      << " " << num(3.3) << " }\n";
  out << "Viewpoint { description \"side\" position " << num(3.3) << " " << num(0.55 * head.y())
      << " " << num(0) << " orientation 0 1 0 1.5708 }\n\n";

  std::vector<std::string> joint_order, segment_order;
  std::ostringstream body_text;
  auto indent = [](int depth) { return std::string(static_cast<size_t>(2 * depth), ' '); };
  std::function<void(const std::string&, int)> writeJoint = [&](const std::string& name,
                                                                int depth) {
    const JointNode& j = joints.at(name);
    joint_order.push_back(name);
    const std::string in = indent(depth);
    body_text << in << "DEF hanim_" << name << " Joint {\n";
    body_text << in << "  name " << quoted(name) << "\n";
    body_text << in << "  center " << vec(frame.toHumanoid(body.joints.at(j.centre_of))) << "\n";
    body_text << in << "  children [\n";
    for (const std::string& seg : j.segments) {
      const auto it = by_segment.find(seg);
      if (it == by_segment.end())
        continue;
      const Mesh& m = *it->second;
      segment_order.push_back(seg);
      const Vec3 origin = segmentOrigin(body, frame, seg);
      const std::string s = indent(depth + 2);
      body_text << s << "DEF hanim_" << seg << " Segment {\n";
      body_text << s << "  name " << quoted(seg) << "\n";
      body_text << s << "  children [\n";
      body_text << s << "    Transform {\n";
      body_text << s << "      translation " << vec(origin) << "\n";
      body_text << s << "      children [\n";
      body_text << s << "        Shape {\n";
      body_text << s << "          appearance Appearance {\n";
      body_text << s << "            material Material { diffuseColor 0.80 0.64 0.55 }\n";
      if (const auto tex = info.textures.find(seg); tex != info.textures.end()) {
        body_text << s << "            texture ImageTexture { url " << quoted(tex->second)
                  << " repeatS FALSE repeatT FALSE }\n";
      }
      body_text << s << "          }\n";
      body_text << s << "          geometry IndexedFaceSet {\n";
      body_text << s << "            solid TRUE\n";
      body_text << s << "            ccw TRUE\n";
      body_text << s << "            creaseAngle 1.2\n";
      body_text << s << "            coord Coordinate { point [\n";
      std::vector<Vec3> local(m.vertices.size());
      for (size_t i = 0; i < local.size(); ++i)
        local[i] = m.vertices[i] - origin;
      // 0.1 mm: far below what two cameras at 3 m resolve.
      body_text << array(local, 3, 4, 4, s + "              ");
      body_text << s << "            ] }\n";
      body_text << s << "            normal Normal { vector [\n";
      body_text << array(m.normals, 3, 3, 4, s + "              ");
      body_text << s << "            ] }\n";
      body_text << s << "            normalPerVertex TRUE\n";
      body_text << s << "            texCoord TextureCoordinate { point [\n";
      body_text << array(m.uv, 2, 4, 6, s + "              ");
      body_text << s << "            ] }\n";
      body_text << s << "            coordIndex [\n";
      std::string indices;
      indices.reserve(m.triangles.size() * 24);
      for (size_t i = 0; i < m.triangles.size(); ++i) {
        if (i % 6 == 0)
          indices += s + "              ";
        for (int c = 0; c < 3; ++c) {
          indices += std::to_string(m.triangles[i][c]);
          indices += ' ';
        }
        indices += (i + 1) % 6 == 0 || i + 1 == m.triangles.size() ? "-1,\n" : "-1, ";
      }
      body_text << indices;
      body_text << s << "            ]\n";
      body_text << s << "          }\n";
      body_text << s << "        }\n";
      body_text << s << "      ]\n";
      body_text << s << "    }\n";
      body_text << s << "  ]\n";
      body_text << s << "}\n";
    }
    for (const std::string& child : j.children)
      writeJoint(child, depth + 2);
    body_text << in << "  ]\n";
    body_text << in << "}\n";
  };
  writeJoint("HumanoidRoot", 2);

  out << "DEF hanim_humanoid Humanoid {\n";
  out << "  name " << quoted("bodybooth_" + info.title) << "\n";
  out << "  version \"1.1\"\n";
  out << "  info [ \"humanoidVersion=1.1\" \"usageRestrictions=none\" ]\n";
  out << "  humanoidBody [\n" << body_text.str() << "  ]\n";
  out << "  joints [";
  for (const std::string& j : joint_order)
    out << " USE hanim_" << j;
  out << " ]\n  segments [";
  for (const std::string& s : segment_order)
    out << " USE hanim_" << s;
  out << " ]\n}\n";
  return out.str();
}

}  // namespace bodybooth::exporter
