#include "host/motion/animate.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "host/export/vrml.hpp"

namespace bodybooth::motion {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const char* kArms[2] = {"l_", "r_"};
const char* kJoints[3] = {"shoulder", "elbow", "wrist"};

// The joint's sign about the humanoid's forward axis: raising the left arm turns +x
// towards +y (positive about +z), the right arm mirrors it; a positive wrist bend turns the
// hand down.
double sign(int arm, int joint) {
  const double mirror = arm == 0 ? 1.0 : -1.0;
  return joint == 2 ? -mirror : mirror;
}

}  // namespace

std::vector<AngleFrame> readAngles(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw AnimateError(path.string() + ": cannot open the angle file");
  std::string line;
  if (!std::getline(in, line) || line != "frame,arm,joint,angle_deg,state") {
    throw AnimateError(path.string() +
                       ": line 1: expected the header frame,arm,joint,angle_deg,state");
  }
  std::vector<AngleFrame> frames;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty())
      continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      f.push_back(cell);
    if (line.back() == ',')
      f.emplace_back();
    const std::string where = path.string() + ": line " + std::to_string(number) + ": ";
    if (f.size() != 5)
      throw AnimateError(where + "expected 5 fields, found " + std::to_string(f.size()));
    const int arm = f[1] == "left" ? 0 : f[1] == "right" ? 1 : -1;
    if (arm < 0)
      throw AnimateError(where + "arm \"" + f[1] + "\" is neither left nor right");
    int joint = -1;
    for (int j = 0; j < 3; ++j) {
      if (f[2] == kJoints[j])
        joint = j;
    }
    if (joint < 0)
      throw AnimateError(where + "joint \"" + f[2] + "\" is not shoulder, elbow or wrist");
    if (f[4] != "tracked" && f[4] != "lost")
      throw AnimateError(where + "state \"" + f[4] + "\" is neither tracked nor lost");
    if (frames.empty() || frames.back().frame != f[0])
      frames.push_back({f[0], {}});
    std::optional<double> angle;
    if (f[4] == "tracked" && !f[3].empty()) {
      try {
        size_t used = 0;
        const double v = std::stod(f[3], &used);
        if (used != f[3].size())
          throw std::invalid_argument("trailing characters");
        if (std::isfinite(v))
          angle = v;
      } catch (const std::logic_error&) {
        throw AnimateError(where + "angle \"" + f[3] + "\" is not a number");
      }
    }
    frames.back().deg[static_cast<size_t>(arm)][static_cast<size_t>(joint)] = angle;
  }
  if (frames.empty())
    throw AnimateError(path.string() + ": no angles");
  return frames;
}

std::map<std::string, Eigen::AngleAxisd> jointRotations(const AngleFrame& a) {
  std::map<std::string, Eigen::AngleAxisd> out;
  for (int arm = 0; arm < 2; ++arm) {
    for (int j = 0; j < 3; ++j) {
      const std::optional<double> deg = a.deg[static_cast<size_t>(arm)][static_cast<size_t>(j)];
      out.emplace(
          std::string(kArms[arm]) + kJoints[j],
          Eigen::AngleAxisd(sign(arm, j) * deg.value_or(0.0) * kDeg, Eigen::Vector3d::UnitZ()));
    }
  }
  return out;
}

std::vector<AngleFrame> holdLostAngles(const std::vector<AngleFrame>& angles) {
  std::vector<AngleFrame> held;
  AngleFrame last;
  for (const AngleFrame& f : angles) {
    for (size_t arm = 0; arm < 2; ++arm)
      for (size_t j = 0; j < 3; ++j)
        if (f.deg[arm][j])
          last.deg[arm][j] = f.deg[arm][j];
    last.frame = f.frame;
    held.push_back(last);
  }
  return held;
}

namespace {
void checkRate(const std::vector<AngleFrame>& angles, double fps) {
  if (angles.empty())
    throw AnimateError("no angle frames to animate");
  if (!(fps > 0 && fps <= 1000))
    throw AnimateError("frame rate " + std::to_string(fps) + " is outside (0, 1000]");
}
}  // namespace

exporter::GltfAnimation gltfAnimation(const std::vector<AngleFrame>& angles, double fps) {
  checkRate(angles, fps);
  exporter::GltfAnimation anim;
  anim.name = "tracked";
  const std::vector<AngleFrame> held = holdLostAngles(angles);
  for (size_t i = 0; i < held.size(); ++i) {
    anim.times.push_back(static_cast<double>(i) / fps);
    for (const auto& [joint, r] : jointRotations(held[i]))
      anim.rotations[joint].emplace_back(r);
  }
  return anim;
}

std::vector<exporter::Mesh> poseMeshes(const std::vector<exporter::Mesh>& meshes,
                                       const recon::Body& body,
                                       const exporter::HumanoidFrame& frame,
                                       const std::map<std::string, Eigen::AngleAxisd>& rotations) {
  // Joint → (parent, centre): only the arms move.
  auto centre = [&](const std::string& j) { return frame.toHumanoid(body.joints.at(j)); };
  std::map<std::string, Eigen::Affine3d> world;
  for (const char* arm : kArms) {
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    for (const char* joint : kJoints) {
      const std::string name = std::string(arm) + joint;
      const Eigen::Vector3d c = centre(name);
      const auto r = rotations.find(name);
      const Eigen::AngleAxisd rot =
          r == rotations.end() ? Eigen::AngleAxisd::Identity() : r->second;
      t = t * Eigen::Translation3d(c) * rot * Eigen::Translation3d(-c);
      world[name] = t;
    }
  }
  std::vector<exporter::Mesh> posed = meshes;
  for (exporter::Mesh& m : posed) {
    const auto it = world.find(m.joint);
    if (it == world.end())
      continue;
    for (auto& v : m.vertices)
      v = it->second * v;
    for (auto& n : m.normals)
      n = it->second.linear() * n;
  }
  return posed;
}

std::string writeAnimatedVrml(const recon::Body& body, const std::vector<exporter::Mesh>& meshes,
                              const exporter::HumanoidFrame& frame,
                              const std::vector<AngleFrame>& angles, double fps,
                              const std::map<std::string, std::string>& textures,
                              const std::string& title) {
  checkRate(angles, fps);
  int held = 0;
  for (const auto& f : angles)
    for (const auto& arm : f.deg)
      for (const auto& a : arm)
        held += a ? 0 : 1;
  std::vector<std::string> notes = {"animated: " + std::to_string(angles.size()) + " frames at " +
                                    std::to_string(fps) + " frames/s"};
  if (held > 0) {
    notes.push_back(std::to_string(held) +
                    " joint readings were lost; the animation holds the last tracked angle there");
  }
  std::string out = exporter::writeVrml(body, meshes, frame, {title, notes, textures});
  std::ostringstream a;
  a.setf(std::ios::fixed);
  a.precision(5);
  const double n = static_cast<double>(angles.size());
  a << "\nDEF bodybooth_clock TimeSensor { cycleInterval " << n / fps << " loop TRUE }\n";
  std::vector<std::map<std::string, Eigen::AngleAxisd>> rot;
  for (const AngleFrame& f : holdLostAngles(angles))
    rot.push_back(jointRotations(f));
  for (const char* arm : kArms) {
    for (const char* joint : kJoints) {
      const std::string name = std::string(arm) + joint;
      a << "DEF anim_" << name << " OrientationInterpolator {\n  key [";
      for (size_t i = 0; i < angles.size(); ++i)
        a << " " << (angles.size() > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
      a << " ]\n  keyValue [";
      for (const auto& r : rot) {
        const Eigen::AngleAxisd& q = r.at(name);
        a << " " << q.axis().x() << " " << q.axis().y() << " " << q.axis().z() << " " << q.angle()
          << ",";
      }
      a << " ]\n}\n";
      a << "ROUTE bodybooth_clock.fraction_changed TO anim_" << name << ".set_fraction\n";
      a << "ROUTE anim_" << name << ".value_changed TO hanim_" << name << ".set_rotation\n";
    }
  }
  return out + a.str();
}

}  // namespace bodybooth::motion
