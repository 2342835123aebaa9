#include "appliance/gpio/gpiod_lines.hpp"

#include <gpiod.hpp>
#include <system_error>
#include <thread>

#include "common/log/log.hpp"

namespace bodybooth::gpio {
namespace {

using Clock = std::chrono::steady_clock;

// `near`: a line already found; a line on its chip is taken from the same chip object
// (libgpiod's line_bulk holds lines of one chip object only).
gpiod::line findLine(const LineRef& ref, const gpiod::line* near = nullptr) {
  try {
    if (near && (ref.chip.empty() || ref.chip == near->get_chip().name())) {
      gpiod::chip chip = near->get_chip();
      gpiod::line line = ref.name.empty() ? chip.get_line(static_cast<unsigned>(ref.offset))
                                          : chip.find_line(ref.name);
      if (line)
        return line;
    }
    if (ref.name.empty()) {
      if (ref.chip.empty() || ref.offset < 0)
        throw GpioError("a GPIO line needs a name, or a chip and an offset");
      gpiod::chip chip(ref.chip);
      if (ref.offset >= static_cast<int>(chip.num_lines()))
        throw GpioError(ref.describe() + ": " + ref.chip + " has only " +
                        std::to_string(chip.num_lines()) + " lines");
      return chip.get_line(static_cast<unsigned>(ref.offset));
    }
    if (!ref.chip.empty()) {
      gpiod::chip chip(ref.chip);
      gpiod::line line = chip.find_line(ref.name);
      if (!line)
        throw GpioError(ref.describe() + ": no such line on " + ref.chip);
      return line;
    }
    gpiod::line line = gpiod::find_line(ref.name);
    if (!line)
      throw GpioError(ref.describe() + ": no GPIO chip has a line of that name");
    return line;
  } catch (const std::system_error& e) {
    throw GpioError(ref.describe() + ": " + (ref.chip.empty() ? "" : ref.chip + ": ") + e.what());
  }
}

void requestOutput(gpiod::line& line, const LineRef& ref, const std::string& consumer) {
  try {
    line.request({consumer, gpiod::line_request::DIRECTION_OUTPUT, 0}, 0);
  } catch (const std::system_error& e) {
    throw GpioError(ref.describe() + ": cannot request it as an output: " + e.what());
  }
}

}  // namespace

std::string LineRef::describe() const {
  if (!name.empty())
    return "line \"" + name + "\"" + (chip.empty() ? "" : " on " + chip);
  return (chip.empty() ? "?" : chip) + " line " + std::to_string(offset);
}

struct GpiodLines::Impl {
  GpiodConfig config;
  gpiod::line button;
  gpiod::line_bulk triggers;
  std::optional<gpiod::line> led_ready, led_busy, led_error;
  booth::Debouncer debouncer;
  Clock::time_point start = Clock::now();

  explicit Impl(const GpiodConfig& c) : config(c), debouncer(c.debounce) {}
  booth::Millis now() const {
    return std::chrono::duration_cast<booth::Millis>(Clock::now() - start);
  }
};

GpiodLines::GpiodLines(const GpiodConfig& config) : impl_(std::make_unique<Impl>(config)) {
  Impl& m = *impl_;
  m.button = findLine(config.button);
  auto flags = gpiod::line_request::FLAG_BIAS_PULL_UP;
  if (config.button_active_low)
    flags |= gpiod::line_request::FLAG_ACTIVE_LOW;
  try {
    m.button.request({config.consumer, gpiod::line_request::EVENT_BOTH_EDGES, flags});
  } catch (const std::system_error& e) {
    throw GpioError(config.button.describe() + ": cannot request it for edge events: " + e.what());
  }
  gpiod::line front = findLine(config.trigger_front);
  gpiod::line side = findLine(config.trigger_side, &front);
  if (front.get_chip().name() != side.get_chip().name())
    throw GpioError("the camera triggers (" + config.trigger_front.describe() + " on " +
                    front.get_chip().name() + ", " + config.trigger_side.describe() + " on " +
                    side.get_chip().name() +
                    ") must be on one GPIO chip to be switched by one request");
  m.triggers = gpiod::line_bulk({front, side});
  try {
    m.triggers.request({config.consumer, gpiod::line_request::DIRECTION_OUTPUT, 0}, {0, 0});
  } catch (const std::system_error& e) {
    throw GpioError("the camera triggers (" + config.trigger_front.describe() + ", " +
                    config.trigger_side.describe() + "): cannot request them: " + e.what());
  }
  auto led = [&](const std::optional<LineRef>& ref, std::optional<gpiod::line>& out) {
    if (!ref)
      return;
    out = findLine(*ref);
    requestOutput(*out, *ref, config.consumer);
  };
  led(config.led_ready, m.led_ready);
  led(config.led_busy, m.led_busy);
  led(config.led_error, m.led_error);
  // The debounced level starts from the line as it is (a button held at start is pressed).
  if (m.button.get_value() != 0) {
    (void)m.debouncer.feed(true, booth::Millis(0));
  }
}

GpiodLines::~GpiodLines() = default;

std::optional<booth::ButtonEvent> GpiodLines::waitButton(booth::Millis timeout) {
  Impl& m = *impl_;
  const booth::Millis until = m.now() + timeout;
  for (;;) {
    if (auto settled = m.debouncer.poll(m.now()))
      return settled;
    const booth::Millis now = m.now();
    // Wake for the next edge, for a pending level to settle, or at the deadline; past the
    // deadline, only take the edges already queued (so a zero timeout polls them).
    const booth::Millis wait =
        now >= until ? booth::Millis(0) : std::min(until - now, m.config.debounce);
    bool edge = false;
    try {
      edge = m.button.event_wait(std::chrono::duration_cast<std::chrono::nanoseconds>(wait));
    } catch (const std::system_error& e) {
      throw GpioError(m.config.button.describe() + ": waiting for an edge: " + e.what());
    }
    if (!edge) {
      if (now >= until)
        return std::nullopt;
      continue;
    }
    const gpiod::line_event ev = m.button.event_read();
    // With FLAG_ACTIVE_LOW a rising edge is the logical one: the press.
    if (auto settled = m.debouncer.feed(ev.event_type == gpiod::line_event::RISING_EDGE, m.now()))
      return settled;
  }
}

void GpiodLines::pulseTriggers(std::chrono::microseconds width) {
  Impl& m = *impl_;
  try {
    m.triggers.set_values({1, 1});
    std::this_thread::sleep_for(width);
    m.triggers.set_values({0, 0});
  } catch (const std::system_error& e) {
    throw GpioError("the camera triggers: " + std::string(e.what()));
  }
}

void GpiodLines::setLeds(booth::LedPattern pattern) {
  Impl& m = *impl_;
  using booth::LedPattern;
  auto set = [&](std::optional<gpiod::line>& led, bool on) {
    if (!led)
      return;
    try {
      led->set_value(on ? 1 : 0);
    } catch (const std::system_error& e) {
      BB_LOG(gpio, Warning) << "LED line " << led->name() << ": " << e.what();
    }
  };
  set(m.led_ready, pattern == LedPattern::Ready || pattern == LedPattern::Prompt);
  set(m.led_busy, pattern == LedPattern::Busy || pattern == LedPattern::Prompt);
  set(m.led_error, pattern == LedPattern::Error);
}

}  // namespace bodybooth::gpio
