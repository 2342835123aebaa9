// glTF 2.0 binary (.glb) of the skinned body: one mesh (positions, normals, the atlas' UVs,
// JOINTS_0 / WEIGHTS_0), one skin over the H-Anim joints as nodes (named as H-Anim names
// them, rest pose = the T-pose, inverse bind matrices the joints' centres undone), the atlas
// embedded as a JPEG, optionally one animation of joint rotations.
//
// Frames: the humanoid frame (x the subject's left, y up, z forwards, metres, origin on the
// floor below the root) is glTF's own (+Y up, the asset facing +Z, +X its left), so
// coordinates are written as they are.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "host/export/skin.hpp"

namespace bodybooth::exporter {

struct GltfAnimation {
  std::string name;
  std::vector<double> times;  // seconds, increasing
  // H-Anim joint → its rotation relative to its parent at each time (times.size() of them).
  std::map<std::string, std::vector<Eigen::Quaterniond>> rotations;
};

struct GltfInfo {
  std::string title;        // e.g. the scan id; names the scene and the mesh
  std::string extras_json;  // a JSON object for the scene's extras (e.g. the measurements)
  const GltfAnimation* animation = nullptr;
  // When set, the scene's extras.world_from_humanoid: the column-major 4 × 4 matrix that
  // puts the model where it stood in the booth's world frame (the calibration cube's).
  const HumanoidFrame* world = nullptr;
  int jpeg_quality = 90;
};

// Throws std::invalid_argument for an animation that does not fit the mesh (a joint it has
// not, a track of the wrong length, times that do not increase) or extras that are not a
// JSON object.
std::string writeGlb(const SkinnedMesh& mesh, const GltfInfo& info);

}  // namespace bodybooth::exporter
