// `bodybooth-host animate`: a scan's body driven by a sequence of joint angles (thesis
// §2.3–2.4, §7.1–7.2.2). The angles rotate the H-Anim joints of the model about the
// humanoid's forward axis (the frontal-plane model of the tracking: shoulder elevation, elbow
// flexion, wrist bend); the result is an animated VRML97 file (a TimeSensor driving one
// OrientationInterpolator per joint) and, over the video the angles came from, the posed
// model's outline on every frame.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/export/gltf.hpp"
#include "host/export/mesh.hpp"
#include "host/recon/body.hpp"

namespace bodybooth::motion {

class AnimateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One frame of angles, degrees; nullopt where the tracker lost the joint.
struct AngleFrame {
  std::string frame;
  // [arm][joint]: arm 0 = left, 1 = right (the subject's); joint 0 shoulder, 1 elbow, 2 wrist.
  std::array<std::array<std::optional<double>, 3>, 2> deg;
};

// Reads angles.csv (frame,arm,joint,angle_deg,state). Throws AnimateError naming the file
// and line of a malformed row; a lost, empty or non-finite angle is read as nullopt.
std::vector<AngleFrame> readAngles(const std::filesystem::path& csv);

// H-Anim joint → rotation (humanoid frame) for one frame: l_/r_shoulder, l_/r_elbow,
// l_/r_wrist, each relative to its parent as an H-Anim Joint's rotation is. A missing angle
// is 0 (the T-pose).
std::map<std::string, Eigen::AngleAxisd> jointRotations(const AngleFrame& angles);

// The frames with every lost angle replaced by the last one tracked before it (0, the
// T-pose, before the first): what the animations show.
std::vector<AngleFrame> holdLostAngles(const std::vector<AngleFrame>& angles);

// The angles as a glTF animation: one rotation track per arm joint, frame i at i / fps
// seconds, lost angles held. Throws AnimateError for no frames or a rate outside (0, 1000].
exporter::GltfAnimation gltfAnimation(const std::vector<AngleFrame>& angles, double fps);

// The meshes posed by those rotations (the Joint hierarchy applied in code, as a VRML
// browser would), vertices in the humanoid frame.
std::vector<exporter::Mesh> poseMeshes(const std::vector<exporter::Mesh>& meshes,
                                       const recon::Body& body,
                                       const exporter::HumanoidFrame& frame,
                                       const std::map<std::string, Eigen::AngleAxisd>& rotations);

// The animated model: the static model's VRML plus the clock, interpolators and ROUTEs.
// `textures`: segment → image URL relative to the output file.
std::string writeAnimatedVrml(const recon::Body& body, const std::vector<exporter::Mesh>& meshes,
                              const exporter::HumanoidFrame& frame,
                              const std::vector<AngleFrame>& angles, double fps,
                              const std::map<std::string, std::string>& textures,
                              const std::string& title);

struct AnimateRequest {
  std::filesystem::path scan_dir;
  std::filesystem::path cameras;
  std::filesystem::path angles;  // angles.csv from `track`
  std::filesystem::path out_dir;
  std::filesystem::path video;  // optional: the frames to draw the posed model over
  double fps = 25;
};

struct AnimateResult {
  size_t frames = 0;
  size_t overlays = 0;
};

// Reconstructs the scan's body, writes OUTDIR/animation.wrl (its textures copied beside
// it), OUTDIR/animation.glb (the skinned body, textured from the scan's textures) and, with a
// video, one OUTDIR/posed/<frame>.png per frame. Throws AnimateError naming the step and the
// reason.
AnimateResult animateScan(const AnimateRequest& request);

}  // namespace bodybooth::motion
