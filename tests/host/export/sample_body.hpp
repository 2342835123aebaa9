// The bundled sample reconstructed once per test binary, as the product does it: the
// appliance processes the capture, the host calibrates and reconstructs (textures written
// into the scan directory), and the body, its meshes and textures are kept for the tests.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/camera/camera.hpp"
#include "host/export/mesh.hpp"
#include "host/export/skin.hpp"
#include "host/export/texture.hpp"
#include "host/recon/body.hpp"
#include "host/recon/measure.hpp"

namespace bodybooth::testing {

struct SampleBody {
  std::filesystem::path scan_dir;  // the reconstructed scan (model.glb, model.wrl, …)
  std::filesystem::path cameras_file;
  std::map<std::string, camera::Camera> cameras;
  recon::Body body;
  exporter::HumanoidFrame frame;
  std::vector<exporter::Mesh> meshes;
  std::vector<exporter::SegmentTexture> textures;
  exporter::SkinnedMesh skinned;  // textured
  recon::Measurements measurements;
};

// Built on first use; the directory is removed when the process exits.
const SampleBody& sampleBody();

}  // namespace bodybooth::testing
