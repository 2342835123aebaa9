// The booth's GPIO lines on libgpiod 1.6's C++ API (gpiod.hpp; the v1 API — the backend is
// kept small so that a v2 port stays easy): the button as an input with pull-up bias and
// edge events, debounced; both camera triggers requested together, so one call switches
// them at the same instant; LEDs. Lines are found by name (on any chip, or on a named chip)
// or by chip and offset.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "appliance/booth/hardware.hpp"

namespace bodybooth::gpio {

// A line: `name` ("button"), searched on `chip` or on every chip when `chip` is empty; or
// `offset` on `chip` ("gpiochip0" or a path) when `name` is empty.
struct LineRef {
  std::string chip;
  std::string name;
  int offset = -1;
  std::string describe() const;  // "line \"button\"", "gpiochip0 line 17"
  bool operator==(const LineRef&) const = default;
};

struct GpiodConfig {
  LineRef button;
  LineRef trigger_front, trigger_side;  // on one chip: they are switched by one request
  std::optional<LineRef> led_ready, led_busy, led_error;
  bool button_active_low = true;  // pressed pulls the line to ground against the pull-up
  booth::Millis debounce{20};
  std::string consumer = "bodyboothd";
  bool operator==(const GpiodConfig&) const = default;
};

// A chip or line that is missing or cannot be requested; the message names it.
class GpioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GpiodLines : public booth::Lines {
 public:
  explicit GpiodLines(const GpiodConfig& config);  // throws GpioError
  ~GpiodLines() override;
  std::optional<booth::ButtonEvent> waitButton(booth::Millis timeout) override;
  void pulseTriggers(std::chrono::microseconds width) override;
  void setLeds(booth::LedPattern pattern) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bodybooth::gpio
