// Triangle meshes of a reconstructed body's surface patches, in the H-Anim humanoid frame
// (metres, x to the subject's left, y up, z forwards, origin on the floor below the
// humanoid root), with per-vertex normals and grid texture coordinates (§6.5: u around the
// slice, v along the part).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "host/recon/body.hpp"

namespace bodybooth::exporter {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

struct Mesh {
  std::string segment;  // H-Anim segment name
  std::string joint;    // the joint it hangs from
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;               // unit, outwards, one per vertex
  std::vector<Vec2> uv;                    // one per vertex, in [0, 1]²
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  // The grid: vertex (i, k) of ring i (0 = the part's first slice) and sample k ≤ ring_size
  // (k = ring_size doubles k = 0 at the seam) is vertices[i (ring_size + 1) + k]; a cap's apex
  // follows the grid.
  int rings = 0;
  int ring_size = 0;
};

// World → humanoid: p_h = Rᵀ (p − origin) with R = body.frame.
struct HumanoidFrame {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Vec3 origin = Vec3::Zero();
  Vec3 toHumanoid(const Vec3& world) const { return r.transpose() * (world - origin); }
  Vec3 toWorld(const Vec3& humanoid) const { return r * humanoid + origin; }
};
HumanoidFrame humanoidFrame(const recon::Body& body);

// The H-Anim LOA-1 joints the product writes (ISO 19774: HumanoidRoot, sacroiliac, vl5,
// skullbase, the arms' and the legs' joints), parents before their children, each child
// after its older siblings.
struct HumanoidJoint {
  std::string name;
  std::string parent;   // "" for HumanoidRoot
  std::string centre;   // the recon::Body::joints key of its centre
  std::string segment;  // the segment hanging from it; "" for none
};
const std::vector<HumanoidJoint>& loa1Joints();

// One mesh per part; the skull is closed at the head top, each hand at the fingertip and
// each foot at the sole.
// Vertices are in the humanoid frame. Throws recon::ReconError when a point is not finite.
std::vector<Mesh> buildMeshes(const recon::Body& body, const HumanoidFrame& frame);

}  // namespace bodybooth::exporter
