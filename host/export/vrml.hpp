// VRML97 output of a reconstructed body: an H-Anim 1.1 humanoid (Humanoid, Joint and
// Segment PROTOs as the H-Anim 1.1 specification declares them), the LOA-1 joints and
// segments: HumanoidRoot (no segment), sacroiliac (pelvis), l_/r_hip (thigh), l_/r_knee
// (calf), l_/r_ankle (hindfoot), vl5 (l5), skullbase (skull), l_/r_shoulder (upperarm),
// l_/r_elbow (forearm), l_/r_wrist (hand); a scan without the legs' joints has no legs.
// Joint centres are in the humanoid frame; each Segment holds one
// IndexedFaceSet (normals, texture coordinates) in its own local frame of §6.4, placed by
// a Transform at the origin of thesis Table 6.1. Rotating a Joint bends the model there.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "host/export/mesh.hpp"

namespace bodybooth::exporter {

struct VrmlInfo {
  std::string title;                            // e.g. the scan id
  std::vector<std::string> notes;               // written into WorldInfo, e.g. "untextured: …"
  std::map<std::string, std::string> textures;  // segment → image file beside the model
};

std::string writeVrml(const recon::Body& body, const std::vector<Mesh>& meshes,
                      const HumanoidFrame& frame, const VrmlInfo& info);

// The origin of a segment's local frame (thesis Table 6.1), humanoid frame.
Vec3 segmentOrigin(const recon::Body& body, const HumanoidFrame& frame, const std::string& segment);

}  // namespace bodybooth::exporter
