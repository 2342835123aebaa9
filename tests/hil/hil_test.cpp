// The real hardware backends against kernel-simulated hardware, inside the HIL VM
// (tests/hil/run): the libgpiod backend on a gpio-sim chip, whose "hardware" side is driven
// and read through sysfs, and the libcamera backend on two vimc cameras. Not run natively:
// it needs the simulated devices (HIL_GPIO_SYSFS names the gpio-sim chip's sysfs folder).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <thread>

#include "appliance/camera/libcamera_cameras.hpp"
#include "appliance/gpio/gpiod_lines.hpp"

namespace bodybooth {
namespace {
using namespace std::chrono_literals;

// The simulated chip's lines (tests/hil/init.sh names them).
constexpr int kTriggerFront = 0, kTriggerSide = 1, kButton = 2, kLedReady = 3, kLedBusy = 4,
              kLedError = 5;

std::string sysfs() {
  const char* s = std::getenv("HIL_GPIO_SYSFS");
  return s ? s : "";
}
void simPull(int line, const char* pull) {
  std::ofstream(sysfs() + "/sim_gpio" + std::to_string(line) + "/pull") << pull;
}
int simValue(int line) {
  int v = -1;
  std::ifstream(sysfs() + "/sim_gpio" + std::to_string(line) + "/value") >> v;
  return v;
}

gpio::GpiodConfig boothLines() {
  gpio::GpiodConfig c;
  c.button.name = "button";
  c.trigger_front.name = "cam0-trigger";
  c.trigger_side.name = "cam1-trigger";
  c.led_ready = gpio::LineRef{"", "led-ready", -1};
  c.led_busy = gpio::LineRef{"", "led-busy", -1};
  c.led_error = gpio::LineRef{"", "led-error", -1};
  c.debounce = 20ms;
  return c;
}

class GpioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(sysfs().empty()) << "HIL_GPIO_SYSFS is not set: run inside tests/hil/run";
  }
};

TEST_F(GpioTest, AButtonPressIsDebouncedIntoOnePressAndOneRelease) {
  gpio::GpiodLines lines(boothLines());
  simPull(kButton, "pull-up");  // released: the pull-up holds the line high
  EXPECT_FALSE(lines.waitButton(150ms)) << "an idle button gave an edge";
  std::thread hand([] {
    std::this_thread::sleep_for(200ms);
    // Contact bounce: a few quick changes, then held for 400 ms.
    for (int i = 0; i < 3; ++i) {
      simPull(kButton, "pull-down");
      std::this_thread::sleep_for(2ms);
      simPull(kButton, "pull-up");
      std::this_thread::sleep_for(2ms);
    }
    simPull(kButton, "pull-down");
    std::this_thread::sleep_for(400ms);
    simPull(kButton, "pull-up");
  });
  const auto press = lines.waitButton(3000ms);
  const auto release = lines.waitButton(3000ms);
  hand.join();
  ASSERT_TRUE(press);
  EXPECT_TRUE(press->pressed);
  ASSERT_TRUE(release);
  EXPECT_FALSE(release->pressed);
  const auto held = release->at - press->at;
  EXPECT_GT(held, 300ms);
  EXPECT_LT(held, 600ms);
  EXPECT_FALSE(lines.waitButton(100ms)) << "the bounces gave extra edges";
}

// A busy loop (the tracking mode's) polls the button with a zero timeout between frames: the
// edges that came meanwhile must still be read and debounced.
TEST_F(GpioTest, AZeroTimeoutPollsTheEdgesAlreadyQueued) {
  gpio::GpiodLines lines(boothLines());
  simPull(kButton, "pull-up");
  EXPECT_FALSE(lines.waitButton(0ms));
  simPull(kButton, "pull-down");  // pressed while the loop is busy elsewhere
  std::optional<booth::ButtonEvent> press;
  for (int frame = 0; frame < 50 && !press; ++frame) {
    std::this_thread::sleep_for(10ms);  // a frame's work
    press = lines.waitButton(0ms);
  }
  simPull(kButton, "pull-up");
  ASSERT_TRUE(press) << "the press was never seen by zero-timeout polls";
  EXPECT_TRUE(press->pressed);
  const auto release = lines.waitButton(1000ms);
  ASSERT_TRUE(release);
  EXPECT_FALSE(release->pressed);
}

TEST_F(GpioTest, BothTriggersSwitchTogetherAndTheLedsFollowThePattern) {
  gpio::GpiodLines lines(boothLines());
  EXPECT_EQ(simValue(kTriggerFront), 0);
  EXPECT_EQ(simValue(kTriggerSide), 0);
  int high_front = 0, high_side = 0, samples = 0;
  std::thread pulse([&] { lines.pulseTriggers(std::chrono::microseconds(300000)); });
  std::this_thread::sleep_for(100ms);
  for (int i = 0; i < 20; ++i, ++samples) {
    high_front += simValue(kTriggerFront);
    high_side += simValue(kTriggerSide);
    std::this_thread::sleep_for(5ms);
  }
  pulse.join();
  EXPECT_EQ(high_front, samples);
  EXPECT_EQ(high_side, samples);
  EXPECT_EQ(simValue(kTriggerFront), 0);
  EXPECT_EQ(simValue(kTriggerSide), 0);

  lines.setLeds(booth::LedPattern::Ready);
  EXPECT_EQ(simValue(kLedReady) * 100 + simValue(kLedBusy) * 10 + simValue(kLedError), 100);
  lines.setLeds(booth::LedPattern::Busy);
  EXPECT_EQ(simValue(kLedReady) * 100 + simValue(kLedBusy) * 10 + simValue(kLedError), 10);
  lines.setLeds(booth::LedPattern::Error);
  EXPECT_EQ(simValue(kLedReady) * 100 + simValue(kLedBusy) * 10 + simValue(kLedError), 1);
}

TEST_F(GpioTest, AMissingLineOrChipIsNamed) {
  gpio::GpiodConfig c = boothLines();
  c.button.name = "no-such-button";
  try {
    gpio::GpiodLines lines(c);
    ADD_FAILURE() << "no error";
  } catch (const gpio::GpioError& e) {
    EXPECT_NE(std::string(e.what()).find("\"no-such-button\""), std::string::npos) << e.what();
  }
  c = boothLines();
  c.button = {"gpiochip9", "", 2};
  try {
    gpio::GpiodLines lines(c);
    ADD_FAILURE() << "no error";
  } catch (const gpio::GpioError& e) {
    EXPECT_NE(std::string(e.what()).find("gpiochip9"), std::string::npos) << e.what();
  }
}

// vimc's test pattern: a size its scaler gives exactly (small: the VM emulates every
// instruction), and no exposure control to lock.
camera::LibcameraConfig smallFrames() {
  camera::LibcameraConfig c;
  c.width = 636;
  c.height = 480;
  c.lock_exposure = false;
  return c;
}

std::string refusal(const camera::LibcameraConfig& c) {
  try {
    camera::LibcameraCameras cams(c);
  } catch (const camera::CameraError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CameraTest, BothCamerasCaptureOneTriggerPairedBySensorTimestamps) {
  camera::LibcameraCameras cams(smallFrames());  // throws unless two cameras are there
  for (const auto& d : cams.describe())
    std::cout << "  " << d << "\n";
  int64_t last = 0;
  for (int shot = 0; shot < 3; ++shot) {
    if (shot == 1)
      cams.lockControls();
    cams.arm(true, true);
    const auto pair = cams.collect(10000ms);
    ASSERT_TRUE(pair.error.empty()) << pair.error;
    ASSERT_TRUE(pair.front && pair.side);
    EXPECT_FALSE(pair.front->image.empty());
    EXPECT_EQ(pair.front->image.type(), CV_8UC3);
    EXPECT_EQ(pair.front->image.cols, 636);
    EXPECT_EQ(pair.front->image.rows, 480);
    EXPECT_GT(pair.front->sensor_timestamp_ns, last);
    last = pair.front->sensor_timestamp_ns;
    const double skew_ms = std::abs(static_cast<double>(pair.front->sensor_timestamp_ns -
                                                        pair.side->sensor_timestamp_ns)) /
                           1e6;
    std::cout << "  shot " << shot << ": front " << pair.front->image.cols << "x"
              << pair.front->image.rows << ", front/side skew " << skew_ms << " ms\n";
    EXPECT_LT(skew_ms, 1000.0);
  }
  cams.unlockControls();
  cams.arm(true, false);
  const auto one = cams.collect(10000ms);
  EXPECT_TRUE(one.front && !one.side) << one.error;
}

TEST(CameraTest, AMissingCameraIsNamed) {
  camera::LibcameraConfig c = smallFrames();
  c.side_id = "platform/no-such-camera";
  try {
    camera::LibcameraCameras cams(c);
    ADD_FAILURE() << "no error";
  } catch (const camera::CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("side camera \"platform/no-such-camera\""),
              std::string::npos)
        << e.what();
  }
}

// vimc's scaler gives 636 columns for 640: the calibration would not hold, so the camera is
// refused with what it would deliver instead.
TEST(CameraTest, ACameraThatWouldDeliverAnotherSizeIsRefused) {
  camera::LibcameraConfig c = smallFrames();
  c.width = 640;
  const std::string e = refusal(c);
  std::cout << "  " << e << "\n";
  EXPECT_NE(e.find("front camera platform/vimc.0"), std::string::npos) << e;
  EXPECT_NE(e.find("refuses 640x480-RGB888 (it would deliver 636x480-RGB888"), std::string::npos)
      << e;
}

TEST(CameraTest, ACameraThatCannotLockItsExposureIsRefused) {
  camera::LibcameraConfig c = smallFrames();
  c.lock_exposure = true;
  const std::string e = refusal(c);
  std::cout << "  " << e << "\n";
  EXPECT_NE(e.find("front camera platform/vimc.0"), std::string::npos) << e;
  EXPECT_NE(e.find("refuses to lock its exposure: it has no ExposureTime control"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace bodybooth
