// The calibration cube (DESIGN.md, thesis §6.1.1): 36 marks, 12 on each of three faces, with
// their centres in the world frame. Read from the cube file (shared/data/booth-s1/calib/
// cube_marks.json layout).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace bodybooth::calib {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CubeMark {
  int id = 0;
  std::string name;                     // e.g. "A_r0c0"
  std::string face;                     // "A", "B" or "C"
  int row = 0;                          // 0 = top
  int col = 0;                          // 0 = leftmost for a viewer facing the face
  Eigen::Vector3d centre;               // world, metres
  std::vector<std::string> visible_in;  // camera names
};

struct Cube {
  double edge_m = 0.0;
  std::vector<CubeMark> marks;
  // The marks a camera sees, and the faces they are on (sorted).
  std::vector<const CubeMark*> visibleIn(const std::string& camera) const;
  std::vector<std::string> facesSeenBy(const std::string& camera) const;
};

// Throws CalibrationError naming the file and the field that is wrong.
Cube loadCube(const std::filesystem::path& path);

}  // namespace bodybooth::calib
