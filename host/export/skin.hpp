// One skinned surface of the whole body, for the tools that animate humanoids (glTF 2.0,
// X3D 4 H-Anim skinning): every segment's patch in one vertex list, each vertex bound to at
// most four H-Anim joints, and the patches' textures packed into one atlas.
//
// The weights (linear blend skinning) change smoothly across every joint. Each joint J
// (but the root) has an axis d_J from its centre c_J towards its child joint (the ankle
// down to the sole, the wrist to the fingertip) and a claim on the surface near it,
//   claim_J(p) = smoothstep((p − c_J)·d_J / 2h_J + ½) · (1 − smoothstep((ρ − g_J) / 0.6 g_J)),
// ρ being p's distance from the axis' line: a band of ±h_J across the joint, h_J the
// limb's median radius there, cut off beyond g_J = 1.25 × its largest radius, so that the
// torso's side is not claimed by the arm. A vertex of the segment hanging from J takes
// 1 − claim_J from J's parent, and each child C of J takes claim_J · claim'_C, where
// claim'_C is C's claim lessened by its siblings' (Π (1 − claim_S)), so that both hips'
// bands meet at the crotch without a jump. The two patches meeting at a joint evaluate the
// same functions there, so they move together when the joint turns: bending a knee or
// elbow 90° neither tears the surface apart nor lets it cave in (tests/host/export).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "host/export/mesh.hpp"
#include "host/export/texture.hpp"

namespace bodybooth::exporter {

struct SkinJoint {
  std::string name;  // H-Anim's
  int parent = -1;   // index into SkinnedMesh::joints; -1 for HumanoidRoot
  Vec3 centre;       // humanoid frame
};

struct SkinnedMesh {
  std::vector<SkinJoint> joints;  // loa1Joints() order: parents before children
  std::vector<Vec3> vertices;     // humanoid frame, the rest pose (the T-pose)
  std::vector<Vec3> normals;
  // In the atlas, glTF's way: (0, 0) is the image's top-left corner. Empty when untextured.
  std::vector<Vec2> uv;
  std::vector<Eigen::Vector3i> triangles;         // counter-clockwise seen from outside
  std::vector<std::array<uint8_t, 4>> influence;  // joint indices, by falling weight
  std::vector<std::array<float, 4>> weight;       // each vertex's sum to 1; unused = 0
  cv::Mat atlas;                                  // 8-bit BGR; empty when untextured
};

// `textures` may be empty (untextured) or hold one image per mesh.
// Throws std::invalid_argument when a texture's segment has no mesh.
SkinnedMesh buildSkinnedMesh(const recon::Body& body, const std::vector<Mesh>& meshes,
                             const HumanoidFrame& frame,
                             const std::vector<SegmentTexture>& textures);

// The vertices posed by local joint rotations (each relative to its parent, about the
// joint's centre, as H-Anim and glTF nodes turn), by linear blend skinning. Joints not named
// stay at rest.
std::vector<Vec3> poseSkinnedMesh(const SkinnedMesh& mesh,
                                  const std::map<std::string, Eigen::Quaterniond>& rotations);

}  // namespace bodybooth::exporter
