#include "host/export/mesh.hpp"

#include <Eigen/Geometry>

namespace bodybooth::exporter {

HumanoidFrame humanoidFrame(const recon::Body& body) {
  HumanoidFrame f;
  f.r = body.frame;
  const Vec3 root = body.joints.at("HumanoidRoot");
  f.origin = {root.x(), root.y(), 0.0};  // the floor (z = 0) below the root
  return f;
}

const std::vector<HumanoidJoint>& loa1Joints() {
  static const std::vector<HumanoidJoint> kJoints = {
      {"HumanoidRoot", "", "HumanoidRoot", ""},
      {"sacroiliac", "HumanoidRoot", "HumanoidRoot", "pelvis"},
      {"l_hip", "sacroiliac", "l_hip", "l_thigh"},
      {"l_knee", "l_hip", "l_knee", "l_calf"},
      {"l_ankle", "l_knee", "l_ankle", "l_hindfoot"},
      {"r_hip", "sacroiliac", "r_hip", "r_thigh"},
      {"r_knee", "r_hip", "r_knee", "r_calf"},
      {"r_ankle", "r_knee", "r_ankle", "r_hindfoot"},
      {"vl5", "HumanoidRoot", "vl5", "l5"},
      {"skullbase", "vl5", "skullbase", "skull"},
      {"l_shoulder", "vl5", "l_shoulder", "l_upperarm"},
      {"l_elbow", "l_shoulder", "l_elbow", "l_forearm"},
      {"l_wrist", "l_elbow", "l_wrist", "l_hand"},
      {"r_shoulder", "vl5", "r_shoulder", "r_upperarm"},
      {"r_elbow", "r_shoulder", "r_elbow", "r_forearm"},
      {"r_wrist", "r_elbow", "r_wrist", "r_hand"},
  };
  return kJoints;
}

std::vector<Mesh> buildMeshes(const recon::Body& body, const HumanoidFrame& frame) {
  std::vector<Mesh> meshes;
  for (const recon::Part& part : body.parts) {
    Mesh mesh;
    mesh.segment = part.segment;
    mesh.joint = part.joint;
    const int rings = static_cast<int>(part.slices.size());
    const int n = static_cast<int>(part.slices.front().ring.size());
    mesh.rings = rings;
    mesh.ring_size = n;
    // n + 1 vertices per ring: the seam is doubled so that u runs 0 … 1 without wrapping.
    for (int i = 0; i < rings; ++i) {
      const auto& ring = part.slices[static_cast<size_t>(i)].ring;
      for (int k = 0; k <= n; ++k) {
        const Vec3 p = frame.toHumanoid(ring[static_cast<size_t>(k % n)]);
        if (!p.allFinite()) {
          throw recon::ReconError("integration: a point of " + part.segment + " is not finite");
        }
        mesh.vertices.push_back(p);
        mesh.uv.emplace_back(static_cast<double>(k) / n,
                             rings > 1 ? 1.0 - static_cast<double>(i) / (rings - 1) : 0.0);
      }
    }
    const int w = n + 1;
    for (int i = 0; i + 1 < rings; ++i) {
      for (int k = 0; k < n; ++k) {
        const int a = i * w + k, b = i * w + k + 1, c = (i + 1) * w + k + 1, d = (i + 1) * w + k;
        mesh.triangles.emplace_back(a, b, c);
        mesh.triangles.emplace_back(a, c, d);
      }
    }
    // Caps: the head top above the skull's first ring, the fingertip beyond the hand's last,
    // the sole below the foot's last.
    auto cap = [&](int ring, const Vec3& apex_world, double v) {
      const int apex = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(frame.toHumanoid(apex_world));
      mesh.uv.emplace_back(0.5, v);
      for (int k = 0; k < n; ++k)
        mesh.triangles.emplace_back(apex, ring * w + k + 1, ring * w + k);
    };
    if (part.segment == "skull") {
      cap(0, body.joints.at("head_top"), 1.0);
    } else if (part.segment.ends_with("_hand")) {
      cap(rings - 1, body.joints.at(part.segment.substr(0, 2) + "fingertip"), 0.0);
    } else if (part.segment.ends_with("_hindfoot")) {
      // The sole: the last ring closed at its centre, on the floor.
      Vec3 sole = Vec3::Zero();
      for (const Vec3& q : part.slices.back().ring)
        sole += q;
      cap(rings - 1, sole / n, 0.0);
    }
    // Orient every triangle outwards: away from the centre of its ring pair.
    Vec3 centre = Vec3::Zero();
    for (const Vec3& p : mesh.vertices)
      centre += p;
    centre /= static_cast<double>(mesh.vertices.size());
    double outward = 0;
    for (const auto& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
      const Vec3 nrm = (mesh.vertices[static_cast<size_t>(t[1])] - a)
                           .cross(mesh.vertices[static_cast<size_t>(t[2])] - a);
      outward += nrm.dot(a - centre);
    }
    if (outward < 0) {
      for (auto& t : mesh.triangles)
        std::swap(t[1], t[2]);
    }
    mesh.normals.assign(mesh.vertices.size(), Vec3::Zero());
    for (const auto& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
      const Vec3 nrm = (mesh.vertices[static_cast<size_t>(t[1])] - a)
                           .cross(mesh.vertices[static_cast<size_t>(t[2])] - a);
      for (int j = 0; j < 3; ++j)
        mesh.normals[static_cast<size_t>(t[j])] += nrm;
    }
    // The doubled seam vertices share one normal.
    for (int i = 0; i < rings; ++i) {
      Vec3& first = mesh.normals[static_cast<size_t>(i * w)];
      Vec3& last = mesh.normals[static_cast<size_t>(i * w + n)];
      first = last = first + last;
    }
    for (Vec3& nrm : mesh.normals) {
      const double len = nrm.norm();
      nrm = len > 1e-15 ? Vec3(nrm / len) : Vec3::UnitY();
    }
    meshes.push_back(std::move(mesh));
  }
  return meshes;
}

}  // namespace bodybooth::exporter
