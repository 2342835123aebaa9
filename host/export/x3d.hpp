// X3D 4.0 (XML encoding) of the skinned body: an HAnimHumanoid (ISO 19774-1:2019, H-Anim
// version 2.0, LOA 1) whose skeleton is the H-Anim joints with their segments, whose skin
// is one Shape over the humanoid's skinCoord and skinNormal, and whose joints carry the
// same weights as the glTF (skinCoordIndex / skinCoordWeight). The texture atlas is
// embedded as a data: URL, so the file stands alone. Viewpoints `front` and `side` as in
// the VRML. Coordinates in the humanoid frame, metres (gltf.hpp). X3D 4's `loa` and
// `skeletalConfiguration` are left at their defaults: view3dscene 4.2 (Debian 12) does not
// know them yet and would warn.
#pragma once

#include <string>
#include <vector>

#include "host/export/skin.hpp"

namespace bodybooth::exporter {

struct X3dInfo {
  std::string title;               // e.g. the scan id
  std::vector<std::string> notes;  // written as meta descriptions, e.g. "untextured: …"
  int jpeg_quality = 90;
};

std::string writeX3d(const SkinnedMesh& mesh, const X3dInfo& info);

}  // namespace bodybooth::exporter
