// The booth's two cameras on libcamera (Debian 12's 0.0.3; API differences of newer releases
// stay behind LIBCAMERA_VERSION checks in the .cpp). Both cameras stream still-capture frames
// continuously with at least two requests queued per stream (some drivers start streaming
// only then). arm() notes the instant of the trigger; collect() takes, from each wanted
// camera, the first frame whose SensorTimestamp is after it, so the two frames of one trigger
// are paired by their sensor timestamps (free-running sensors; a sensor with an external
// trigger input wired to the trigger line exposes on the pulse itself). lockControls() fixes
// exposure time, analogue gain and white balance (colour gains) at the values of the last
// frame, where the camera offers those controls. A camera that would deliver another size
// than the one asked for, or that cannot lock its exposure, is refused with a CameraError.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "appliance/booth/hardware.hpp"

namespace bodybooth::camera {

struct LibcameraConfig {
  std::string front_id;  // libcamera camera id; "" = the first camera in id order
  std::string side_id;   // "" = the second
  int width = 1920;
  int height = 1080;
  int buffers = 4;  // requests queued per stream (at least 2)
  // A camera without an ExposureTime control is refused (its auto exposure would change
  // between the background plate and the scan); false accepts it.
  bool lock_exposure = true;
  bool operator==(const LibcameraConfig&) const = default;
};

// A camera that is missing, refuses the configuration or fails; the message names it.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LibcameraCameras : public booth::Cameras {
 public:
  explicit LibcameraCameras(const LibcameraConfig& config);  // throws CameraError
  ~LibcameraCameras() override;
  void lockControls() override { setControls(true); }
  void unlockControls() override { setControls(false); }
  void arm(bool front, bool side) override;
  Pair collect(booth::Millis timeout) override;

  // False once a camera stopped completing requests (its device went away without libcamera
  // noticing): a frame was wanted of it more than 2 s ago and no request has completed since
  // (so a camera in external-trigger mode, silent between triggers, counts as healthy).
  // libcamera 0.0.3 cannot stop such a camera without aborting the process, so the owner
  // must not destroy this object but restart the process (systemd does).
  bool healthy() const;

  // What the cameras are and how they were configured ("front: platform/vimc.0 Sensor B,
  // 1920x1080-BGR888, locks exposure gain"), for the log and the host's status.
  std::vector<std::string> describe() const;

 private:
  void setControls(bool locked);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bodybooth::camera
