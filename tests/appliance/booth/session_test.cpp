// The scan state machine driven by the fakes through every branch: a whole scan, a long
// press that cancels, a skewed T-pose and a failed pose check that are re-prompted, retries
// that run out, an idle booth; and the debouncer of the button.
#include "appliance/booth/session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "appliance/booth/fakes.hpp"
#include "appliance/uplink/uplink.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/seal/seal.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::booth {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spool_ = fs::temp_directory_path() /
             ("bodybooth-session-" + std::to_string(::getpid()) + "-" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(spool_);
    config_.spool_dir = spool_;
    config_.countdown = 500ms;
    config_.pipeline.provenance = {"booth-3", "sha256:cafe", "sha256:f00d"};
  }
  void TearDown() override {
    if (!HasFailure())
      fs::remove_all(spool_);
  }
  std::deque<ButtonEvent> onePress() {
    std::deque<ButtonEvent> e;
    ScriptedLines::press(e, 100ms, 200ms);
    return e;
  }
  std::vector<fs::path> spooled() const {
    std::vector<fs::path> out;
    if (fs::exists(spool_))
      for (const auto& e : fs::directory_iterator(spool_))
        out.push_back(e.path());
    return out;
  }
  fs::path spool_;
  SessionConfig config_;
};

TEST_F(SessionTest, AWholeScanIsSpooled) {
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Spooled) << r.error;
  EXPECT_EQ(prompter.steps, (std::vector<std::string>{"tpose", "joint", "arms_side"}));
  EXPECT_EQ(lines.pulses, 4);  // plates, T-pose, joint view, arms-side view
  EXPECT_EQ(lines.leds.back(), LedPattern::Ready);
  EXPECT_FALSE(cams.locked());
  ASSERT_EQ(spooled().size(), 1u);
  EXPECT_EQ(spooled()[0], r.scan_dir);
  const scan::Manifest m = scan::readManifest(r.scan_dir);
  EXPECT_TRUE(m.ok());
  EXPECT_EQ(r.scan_dir.filename(), m.scan_id);
  EXPECT_EQ(m.appliance_id, "booth-3");
  EXPECT_EQ(m.calibration_id, "sha256:cafe");
  EXPECT_EQ(m.config_digest, "sha256:f00d");
  for (const char* raw :
       {"background_front.jpg", "tpose_side.jpg", "joint_front.jpg", "armsside_front.jpg"})
    EXPECT_TRUE(fs::exists(r.scan_dir / "raw" / raw)) << raw;
}

// A booth that seals its spool keeps only the sealed package: no plain file, nothing of the
// person's in the clear; the host's key opens it to the whole scan.
TEST_F(SessionTest, ASealedSpoolHoldsNothingInTheClear) {
  const fs::path pki = spool_.parent_path() / (spool_.filename().string() + "-pki");
  const std::string certs = std::string(BODYBOOTH_CERTS_SCRIPT) + " ";
  ASSERT_EQ(std::system((certs + "ca " + pki.string() + " > /dev/null && " + certs + "host " +
                         pki.string() + " host-1 > /dev/null")
                            .c_str()),
            0);
  config_.seal_to = pki / "host-1.crt";
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Spooled) << r.error;
  ASSERT_EQ(spooled().size(), 1u);
  EXPECT_EQ(spooled()[0], r.scan_dir);
  ASSERT_TRUE(fs::is_regular_file(r.scan_dir));
  EXPECT_EQ(r.scan_dir.extension(), ".sealed");
  EXPECT_EQ(uplink::spooledPackages(spool_), std::vector<fs::path>{r.scan_dir});
  std::ifstream in(r.scan_dir, std::ios::binary);
  const std::string sealed((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(sealed.find("bodybooth.scan"), std::string::npos) << "the manifest shows through";
  const wire::v1::ScanPackage p =
      seal::unsealPackage(sealed, pki / "host-1.crt", pki / "host-1.key");
  EXPECT_EQ(p.scan_id() + ".sealed", r.scan_dir.filename().string());
  EXPECT_NO_THROW(wire::checkPackage(p));
  fs::remove_all(pki);
}

TEST_F(SessionTest, ALongPressCancelsDuringTheCountdown) {
  std::deque<ButtonEvent> edges = onePress();
  ScriptedLines::press(edges, 400ms, 2000ms);  // during the T-pose countdown
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
  ScriptedLines lines(edges);
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  EXPECT_EQ(r.outcome, Outcome::Cancelled);
  EXPECT_EQ(lines.pulses, 1);  // the plates only
  EXPECT_TRUE(spooled().empty());
  EXPECT_EQ(lines.leds.back(), LedPattern::Error);
}

TEST_F(SessionTest, AShortPressDuringTheCountdownDoesNotCancel) {
  std::deque<ButtonEvent> edges = onePress();
  ScriptedLines::press(edges, 400ms, 100ms);
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
  ScriptedLines lines(edges);
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  EXPECT_EQ(session.runOnce(10s).outcome, Outcome::Spooled);
}

TEST_F(SessionTest, ASkewedTPoseIsTakenAgain) {
  auto script = ReplayCameras::captureDirectory(kSample);
  auto skewed = script[1];
  skewed.skew_ms = 30;
  script.insert(script.begin() + 1, skewed);
  ReplayCameras cams(script);
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Spooled) << r.error;
  EXPECT_EQ(prompter.steps, (std::vector<std::string>{"tpose", "tpose", "joint", "arms_side"}));
  EXPECT_NE(std::find_if(r.log.begin(), r.log.end(),
                         [](const std::string& l) { return l.find("skew") != std::string::npos; }),
            r.log.end());
}

TEST_F(SessionTest, ACameraThatNeverDeliversFailsTheStepAndKeepsTheScan) {
  auto script = ReplayCameras::captureDirectory(kSample);
  script.erase(script.begin() + 2, script.end());
  for (int i = 0; i < 3; ++i)
    script.push_back({{}, {}});  // the joint view: no frame, three times
  ReplayCameras cams(script);
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  config_.max_retries = 2;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Failed);
  EXPECT_EQ(r.error, "joint: capture: front camera: timeout");
  ASSERT_EQ(spooled().size(), 1u);
  const scan::Manifest m = scan::readManifest(r.scan_dir);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.errors[0].step, "joint step");
  EXPECT_EQ(m.appliance_id, "booth-3") << "a failed scan says who made it too";
}

TEST_F(SessionTest, AFailedPoseCheckRepromptsThatStep) {
  // The first joint view shows straight arms (the T-pose image): its check fails, the step
  // is prompted again and the real joint view passes.
  auto script = ReplayCameras::captureDirectory(kSample);
  script[2].front = kSample / "images/tpose_front.jpg";
  script.push_back({kSample / "images/joint_front.jpg", {}});
  ReplayCameras cams(script);
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Spooled) << r.error;
  EXPECT_EQ(prompter.steps, (std::vector<std::string>{"tpose", "joint", "arms_side", "joint"}));
  // The step taken again says why: what the joint view's check found.
  ASSERT_EQ(prompter.reasons.size(), 4u);
  EXPECT_EQ(prompter.reasons[0] + prompter.reasons[1] + prompter.reasons[2], "");
  EXPECT_NE(prompter.reasons[3].find("zig-zag"), std::string::npos) << prompter.reasons[3];
  EXPECT_EQ(cams.remaining(), 0u);
}

TEST_F(SessionTest, PoseChecksThatKeepFailingEndTheScanWithTheReason) {
  auto script = ReplayCameras::captureDirectory(kSample);
  script[2].front = kSample / "images/tpose_front.jpg";
  script.push_back({kSample / "images/tpose_front.jpg", {}});
  ReplayCameras cams(script);
  ScriptedLines lines(onePress());
  RecordingPrompter prompter;
  config_.max_retries = 1;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  ASSERT_EQ(r.outcome, Outcome::Failed);
  EXPECT_EQ(r.error.rfind("joint view: ", 0), 0u) << r.error;
  ASSERT_EQ(spooled().size(), 1u);
  EXPECT_TRUE(fs::exists(r.scan_dir / "raw/joint_front.jpg"));
  EXPECT_TRUE(fs::exists(r.scan_dir / "front_mask.png"));  // partial outputs kept
}

TEST_F(SessionTest, AnIdleBoothWaitsAndIgnoresALongPress) {
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
  {
    ScriptedLines lines({});
    RecordingPrompter prompter;
    ScanSession session(cams, lines, prompter, config_);
    EXPECT_EQ(session.runOnce(5s).outcome, Outcome::NoPress);
    EXPECT_EQ(lines.now, 5s);
    EXPECT_EQ(lines.pulses, 0);
  }
  std::deque<ButtonEvent> edges;
  ScriptedLines::press(edges, 100ms, 3000ms);  // long: ignored while idle
  ScriptedLines::press(edges, 4000ms, 200ms);
  ScriptedLines lines(edges);
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  const SessionResult r = session.runOnce(10s);
  EXPECT_EQ(r.outcome, Outcome::Spooled) << r.error;
  EXPECT_EQ(r.log.front(), "long press while idle: ignored");
}

TEST(SessionConfigTest, BadValuesAreNamed) {
  SessionConfig c;
  c.spool_dir = "/tmp/x";
  EXPECT_NO_THROW(c.check());
  c.max_retries = -1;
  EXPECT_THROW(c.check(), std::invalid_argument);
  c = {};
  EXPECT_THROW(c.check(), std::invalid_argument);  // no spool directory
  c.spool_dir = "/tmp/x";
  c.max_skew_ms = 0;
  try {
    c.check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_skew_ms"), std::string::npos);
  }
}

TEST(DebouncerTest, BouncesCollapseIntoOneEdge) {
  Debouncer d(20ms);
  EXPECT_FALSE(d.feed(true, 100ms));
  EXPECT_FALSE(d.feed(false, 102ms));  // bounce
  EXPECT_FALSE(d.feed(true, 104ms));
  EXPECT_FALSE(d.poll(110ms));
  const auto press = d.poll(125ms);
  ASSERT_TRUE(press);
  EXPECT_TRUE(press->pressed);
  EXPECT_EQ(press->at, 124ms);
  EXPECT_FALSE(d.feed(false, 300ms));
  EXPECT_FALSE(d.feed(true, 305ms));  // bounce back: no release yet
  EXPECT_FALSE(d.poll(400ms));        // still pressed
  EXPECT_FALSE(d.feed(false, 500ms));
  const auto release = d.feed(true, 530ms);  // the release settled at 520 before this edge
  ASSERT_TRUE(release);
  EXPECT_FALSE(release->pressed);
  EXPECT_EQ(release->at, 520ms);
}

// Tracking mode: a scan first (its manifest gives the tracking model), then the sample's
// tracking frames in video mode, each handed on as it is measured.
class TrackingSessionTest : public SessionTest {
 protected:
  void SetUp() override {
    SessionTest::SetUp();
    ReplayCameras cams(ReplayCameras::captureDirectory(kSample));
    ScriptedLines lines(onePress());
    RecordingPrompter prompter;
    const SessionResult r = ScanSession(cams, lines, prompter, config_).runOnce(10s);
    ASSERT_EQ(r.outcome, Outcome::Spooled) << r.error;
    model_ = pipeline::trackingModelOf(scan::readManifest(r.scan_dir));
  }
  vision::TrackingModel model_;
};

TEST_F(TrackingSessionTest, EachFrameIsHandedOnAsItIsMeasured) {
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample), ReplayCameras::videoFrames(kSample));
  ScriptedLines lines({});
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  std::vector<int> indices;
  int64_t last_ts = 0;
  int tracked_shoulders = 0;
  const TrackingResult r =
      session.track(model_, {12, 0ms}, [&](int i, int64_t ts, const vision::BodyTrack& t) {
        indices.push_back(i);
        EXPECT_GT(ts, last_ts);
        last_ts = ts;
        EXPECT_EQ(t.silhouette.cols, 640);  // the half-size frames; plate and model scaled
        for (const vision::ArmTrack& arm : t.arms)
          tracked_shoulders += arm.shoulder_joint.state == vision::JointState::Tracked ? 1 : 0;
        EXPECT_EQ(lines.leds.back(), LedPattern::Busy);
      });
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(r.ended, "12 frames");
  EXPECT_EQ(indices.size(), 12u);
  EXPECT_EQ(indices.back(), 11);
  EXPECT_EQ(tracked_shoulders, 24);  // the arms are out in every frame of the sequence
  EXPECT_EQ(lines.pulses, 1 + 12);   // the plates, then one trigger per frame
  EXPECT_EQ(lines.leds.back(), LedPattern::Ready);
}

TEST_F(TrackingSessionTest, APressTheEndOfTheVideoOrNoLimitEndsIt) {
  const auto frames = ReplayCameras::videoFrames(kSample);
  ASSERT_GE(frames.size(), 10u);
  {
    std::deque<ButtonEvent> edges;
    ScriptedLines::press(edges, 1000ms, 200ms);
    ReplayCameras cams(ReplayCameras::captureDirectory(kSample), frames);
    ScriptedLines lines(edges);
    RecordingPrompter prompter;
    ScanSession session(cams, lines, prompter, config_);
    const TrackingResult r = session.track(model_, {0, 3600s}, [&](int i, int64_t, const auto&) {
      if (i == 4)
        lines.now = 1000ms;  // the subject presses the button during frame 4
    });
    EXPECT_EQ(r.frames, 5);
    EXPECT_EQ(r.ended, "the button was pressed");
  }
  {
    ReplayCameras cams(ReplayCameras::captureDirectory(kSample),
                       std::deque<fs::path>(frames.begin(), frames.begin() + 3));
    ScriptedLines lines({});
    RecordingPrompter prompter;
    ScanSession session(cams, lines, prompter, config_);
    const TrackingResult r = session.track(model_, {100, 0ms}, [](int, int64_t, const auto&) {});
    EXPECT_EQ(r.frames, 3);
    EXPECT_EQ(r.ended, "no frame: replay: the video ended");
    EXPECT_TRUE(r.error.empty());
  }
  {
    ReplayCameras cams(ReplayCameras::captureDirectory(kSample), frames);
    ScriptedLines lines({});
    RecordingPrompter prompter;
    ScanSession session(cams, lines, prompter, config_);
    const TrackingResult r = session.track(model_, {}, [](int, int64_t, const auto&) {});
    EXPECT_EQ(r.error, "tracking needs a frame limit or a duration");
    EXPECT_EQ(lines.pulses, 0);
  }
}

// A model of another camera shape is refused before any frame is handed on.
TEST_F(TrackingSessionTest, AModelOfAnotherCameraShapeIsAnError) {
  ReplayCameras cams(ReplayCameras::captureDirectory(kSample), ReplayCameras::videoFrames(kSample));
  ScriptedLines lines({});
  RecordingPrompter prompter;
  ScanSession session(cams, lines, prompter, config_);
  vision::TrackingModel square = model_;
  square.height = square.width;
  int handed = 0;
  const TrackingResult r =
      session.track(square, {5, 0ms}, [&](int, int64_t, const auto&) { ++handed; });
  EXPECT_EQ(handed, 0);
  EXPECT_NE(r.error.find("tracking: frame 0: frames are 640×480, not the shape of the scan's"),
            std::string::npos)
      << r.error;
  EXPECT_EQ(lines.leds.back(), LedPattern::Ready);
}

TEST(SpoolTest, InterruptedScansAreSetAsideNeverUploaded) {
  const fs::path spool =
      fs::temp_directory_path() / ("bodybooth-interrupted-" + std::to_string(::getpid()));
  fs::remove_all(spool);
  fs::create_directories(spool / ".incoming-abc/raw");
  fs::create_directories(spool / "0b9f6c5e-7a53-4c57-9b2c-6a1f0f7d2e10");  // a complete scan
  const auto moved = setAsideInterrupted(spool);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_EQ(moved[0], spool / "interrupted/incoming-abc");
  EXPECT_TRUE(fs::exists(spool / "interrupted/incoming-abc/raw"));
  EXPECT_FALSE(fs::exists(spool / ".incoming-abc"));
  EXPECT_TRUE(fs::exists(spool / "0b9f6c5e-7a53-4c57-9b2c-6a1f0f7d2e10"));
  EXPECT_TRUE(setAsideInterrupted(spool).empty());
  EXPECT_TRUE(setAsideInterrupted(spool / "missing").empty());
  fs::remove_all(spool);
}

}  // namespace
}  // namespace bodybooth::booth
