// The booth's hardware behind narrow interfaces (DESIGN.md "The booth and one scan"): the two
// cameras, the GPIO lines (button, both camera triggers, LEDs) and the prompts to the subject.
// The scan logic never knows which backend it has: the real ones (libcamera, libgpiod) or the
// test ones (replayed frames, scripted presses) in fakes.hpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>

namespace bodybooth::booth {

using Millis = std::chrono::milliseconds;

struct Frame {
  cv::Mat image;                    // 8-bit BGR
  int64_t sensor_timestamp_ns = 0;  // the sensor's own timestamp of the exposure
};

// Both cameras. `arm` queues requests on the wanted cameras so that the next trigger pulse
// exposes them; `collect` returns the frames of that exposure.
class Cameras {
 public:
  virtual ~Cameras() = default;
  // Exposure, gain and white balance fixed at their current values (after the plates), or
  // released to auto.
  virtual void lockControls() = 0;
  virtual void unlockControls() = 0;
  virtual void arm(bool front, bool side) = 0;
  struct Pair {
    std::optional<Frame> front, side;
    std::string error;  // why a wanted frame is missing, e.g. "front camera: timeout"
  };
  virtual Pair collect(Millis timeout) = 0;
  // Video for joint tracking: front-camera frames one after another until switched back (a
  // camera may stream otherwise meanwhile; the default changes nothing).
  virtual void setVideoMode(bool /*on*/) {}
};

enum class LedPattern { Off, Ready, Busy, Prompt, Error };

struct ButtonEvent {
  bool pressed = false;  // false = released
  Millis at{0};          // since the backend started
};

// The GPIO lines.
class Lines {
 public:
  virtual ~Lines() = default;
  // The next debounced button edge, or nullopt after `timeout` (0: a poll, which still takes
  // the edges that came since the last call).
  virtual std::optional<ButtonEvent> waitButton(Millis timeout) = 0;
  // Both camera triggers high for `width`, switched together by one request.
  virtual void pulseTriggers(std::chrono::microseconds width) = 0;
  virtual void setLeds(LedPattern pattern) = 0;
};

// What to tell the subject: run the configured prompt command of a step (audio, display).
// `reason` is empty the first time a step is prompted; when it is prompted again, it is what
// went wrong the last time ("the left upper arm is 31° below horizontal (stretch both arms
// out horizontally)"), for the subject to hear or read.
class Prompter {
 public:
  virtual ~Prompter() = default;
  virtual void prompt(const std::string& step, const std::string& reason) = 0;
  // What the booth does meanwhile, for a screen: "capturing" (the countdown is over),
  // "processing" (every view is taken). Nothing by default.
  virtual void working(const std::string& /*what*/) {}
};

// Debounces raw button edges: an edge counts once the line has held its new level for
// `settle`; bounces in between are dropped. Used by the libgpiod backend; pure.
class Debouncer {
 public:
  explicit Debouncer(Millis settle) : settle_(settle) {}
  // Feed every raw edge (level after it, time); returns an event when a level has settled.
  // Call `poll(now)` when no edge comes, to settle the last one.
  std::optional<ButtonEvent> feed(bool level, Millis at);
  std::optional<ButtonEvent> poll(Millis now);

 private:
  Millis settle_;
  bool stable_ = false;          // the debounced level
  std::optional<bool> pending_;  // a level waiting to settle
  Millis since_{0};
};

}  // namespace bodybooth::booth
