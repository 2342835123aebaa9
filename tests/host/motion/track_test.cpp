// Joint tracking on the bundled sample's 40-frame sequence (half-size frames of the front
// camera, a full-size plate and scan), against its per-frame ground-truth angles; and the
// honest "lost" state and clear errors for bad input.
#include "host/motion/track.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::motion {
namespace {

namespace fs = std::filesystem;
const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class TrackTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("bodybooth-track-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    std::vector<scan::StepError> errors;
    const auto m = pipeline::processCapture(pipeline::loadCapture(kSample, errors), root_ / "scan",
                                            {}, errors);
    ASSERT_TRUE(m.ok());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static TrackRequest request(const fs::path& video, const std::string& out) {
    TrackRequest r;
    r.scan_dir = root_ / "scan";
    r.background = kSample / "images/background_front.jpg";
    r.video = video;
    r.out_dir = root_ / out;
    return r;
  }
  static inline fs::path root_;
};

// RMS errors (degrees) of θS, θE, θW against the sample's ground truth, and the lost
// readings of each.
struct AngleErrors {
  double rms[3] = {0, 0, 0};
  double worst[3] = {0, 0, 0};  // largest |error| of a tracked reading
  int readings[3] = {0, 0, 0};
  int lost[3] = {0, 0, 0};
};
AngleErrors againstGroundTruth(const TrackResult& r) {
  std::ifstream in(kSample / "gt_tracking.json");
  const auto gt = nlohmann::json::parse(in);
  EXPECT_EQ(r.frames.size(), gt["frames"].size());
  const char* keys[3] = {"upperarm_elevation_deg", "elbow_flexion_deg", "wrist_bend_deg"};
  AngleErrors out;
  double sq[3] = {0, 0, 0};
  for (size_t i = 0; i < std::min(r.frames.size(), gt["frames"].size()); ++i) {
    for (size_t a = 0; a < 2; ++a) {
      const auto& truth = gt["frames"][i]["frontal_plane_angles"][a == 0 ? "left" : "right"];
      for (size_t j = 0; j < 3; ++j) {
        const vision::TrackedJoint& joint = r.frames[i].arms[a].joint(j);
        if (joint.state != vision::JointState::Tracked) {
          ++out.lost[j];
          continue;
        }
        const double e = joint.angle_deg - truth[keys[j]].get<double>();
        sq[j] += e * e;
        out.worst[j] = std::max(out.worst[j], std::abs(e));
        ++out.readings[j];
      }
    }
  }
  for (size_t j = 0; j < 3; ++j) {
    out.rms[j] = std::sqrt(sq[j] / std::max(out.readings[j], 1));
    std::printf("%-8s RMS %.2f° (worst %.1f°) over %d readings, %d lost\n", vision::kJointNames[j],
                out.rms[j], out.worst[j], out.readings[j], out.lost[j]);
  }
  return out;
}

// The targets, 5°, 5° and 8°: the sample's frames read 2.1°, 2.1°, 3.5° (2.6°, 3.3°, 3.6°
// through the MJPEG file), with the elbow on the bones under the arm's centre lines (the
// scan's offsets; 4.6°, 6.7°, 4.1° taken as centred). A reading 25° off is a joint the frame
// does not show reported as tracked (the hand on a shadow, say): none may be.
void expectTheFiguresReached(const AngleErrors& e) {
  EXPECT_LT(e.rms[0], 5.0);
  EXPECT_LT(e.rms[1], 5.0);
  EXPECT_LT(e.rms[2], 8.0);
  for (size_t j = 0; j < 3; ++j)
    EXPECT_LT(e.worst[j], 25.0) << vision::kJointNames[j];
  EXPECT_EQ(e.lost[0] + e.lost[1], 0);
  EXPECT_LE(e.lost[2], 12);
}

TEST_F(TrackTest, SampleSequenceAgainstTheGroundTruth) {
  const TrackResult r = track(request(kSample / "tracking/frames", "sample"));
  expectTheFiguresReached(againstGroundTruth(r));
  // The sequence moves the arms only: the head reads upright in every frame.
  double worst_tilt = 0;
  for (const FrameAngles& f : r.frames) {
    ASSERT_TRUE(f.head_tilt_deg.has_value()) << f.frame;
    worst_tilt = std::max(worst_tilt, std::abs(*f.head_tilt_deg));
  }
  std::printf("head tilt within %.1f° of upright\n", worst_tilt);
  EXPECT_LT(worst_tilt, 3.5);

  std::ifstream csv(root_ / "sample/angles.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "frame,arm,joint,angle_deg,state");
  int lines = 0;
  for (std::string line; std::getline(csv, line);)
    ++lines;
  EXPECT_EQ(lines, 40 * 6);
  EXPECT_TRUE(fs::exists(root_ / "sample/angles.json"));
  EXPECT_TRUE(fs::exists(root_ / "sample/overlay/f000.png"));
}

// The same sequence as a video file (Motion-JPEG in AVI, written here through FFmpeg): the
// frames come out of the decoder, named by number, and track as well as the frame files.
TEST_F(TrackTest, AVideoFileTracksAsWellAsItsFrames) {
  const fs::path video = root_ / "sequence.avi";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kSample / "tracking/frames"))
    files.push_back(e.path());
  std::sort(files.begin(), files.end());
  {
    cv::VideoWriter writer(video.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {640, 480});
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write Motion-JPEG through FFmpeg here";
    for (const fs::path& f : files)
      writer.write(cv::imread(f.string()));
  }
  const TrackResult r = track(request(video, "video"));
  ASSERT_EQ(r.frames.size(), files.size());
  EXPECT_EQ(r.frames.front().frame, "frame_00000");
  // Encoded once more (a JPEG of a JPEG, about 3 DN from the frames), the arms move by a
  // pixel or two here and there; the figures against the ground truth stay those reached.
  expectTheFiguresReached(againstGroundTruth(r));
  EXPECT_TRUE(fs::exists(root_ / "video/overlay/frame_00000.png"));
}

TEST_F(TrackTest, JointsThatAreNotSeenAreLostNotGuessed) {
  // Frame 0: the subject left the booth (the plate itself). Frame 1: a real frame with the
  // image right half (the subject's left arm) replaced by the plate.
  const fs::path dir = root_ / "partial-frames";
  fs::create_directories(dir);
  cv::Mat plate = cv::imread((kSample / "images/background_front.jpg").string());
  cv::resize(plate, plate, {640, 480}, 0, 0, cv::INTER_AREA);
  cv::Mat frame = cv::imread((kSample / "tracking/frames/f010.jpg").string());
  cv::imwrite((dir / "a_empty.png").string(), plate);
  plate(cv::Rect(340, 0, 300, 480)).copyTo(frame(cv::Rect(340, 0, 300, 480)));
  cv::imwrite((dir / "b_one_arm.png").string(), frame);
  const TrackResult r = track(request(dir, "partial"));
  ASSERT_EQ(r.frames.size(), 2u);
  for (const auto& arm : r.frames[0].arms) {
    EXPECT_EQ(arm.shoulder_joint.state, vision::JointState::Lost);
    EXPECT_EQ(arm.elbow_joint.state, vision::JointState::Lost);
    EXPECT_EQ(arm.wrist_joint.state, vision::JointState::Lost);
    EXPECT_FALSE(arm.shoulder_joint.reason.empty());
  }
  // The legs' band lost its left leg's outer part (its width 21 % less): no sideways shift is
  // read from it, or both shoulders would move 7.5 px, the left one onto the flank.
  EXPECT_FALSE(r.frames[1].legs_shift_px) << *r.frames[1].legs_shift_px;
  const auto& left = r.frames[1].arms[0];
  const auto& right = r.frames[1].arms[1];
  EXPECT_EQ(left.shoulder_joint.state, vision::JointState::Lost) << left.shoulder_joint.angle_deg;
  EXPECT_EQ(left.elbow_joint.state, vision::JointState::Lost);
  EXPECT_EQ(left.wrist_joint.state, vision::JointState::Lost);
  EXPECT_EQ(right.shoulder_joint.state, vision::JointState::Tracked) << right.shoulder_joint.reason;
  EXPECT_EQ(right.elbow_joint.state, vision::JointState::Tracked) << right.elbow_joint.reason;
}

TEST_F(TrackTest, BadInputIsAClearError) {
  auto message = [&](TrackRequest r) {
    try {
      track(r);
    } catch (const TrackError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const fs::path text = root_ / "not-a-video.mp4";
  std::ofstream(text) << "not a video";
  EXPECT_NE(message(request(text, "x")).find("cannot open it as a video"), std::string::npos);
  EXPECT_NE(message(request(root_ / "missing", "x")).find("no such video file"), std::string::npos);
  const fs::path empty = root_ / "empty-dir";
  fs::create_directories(empty);
  EXPECT_NE(message(request(empty, "x")).find("no .jpg or .png frames"), std::string::npos);
  // A background of another shape than the frames.
  const fs::path wide = root_ / "wide.png";
  cv::imwrite(wide.string(), cv::Mat(400, 1000, CV_8UC3, cv::Scalar(200, 80, 20)));
  TrackRequest r = request(kSample / "tracking/frames", "x");
  r.background = wide;
  EXPECT_NE(message(r).find("not the shape of the 640×480 frames"), std::string::npos)
      << message(r);
  r.background = root_ / "nothing.png";
  EXPECT_NE(message(r).find("the background image: " + (root_ / "nothing.png").string() +
                            ": cannot open"),
            std::string::npos)
      << message(r);
  // A scan without shoulders.
  const fs::path scan = root_ / "scan-no-shoulder";
  fs::copy(root_ / "scan", scan);
  scan::Manifest m = scan::readManifest(scan);
  m.views.at(scan::ViewId::Front).joints.erase("l_shoulder");
  scan::writeManifest(scan, m);
  r = request(kSample / "tracking/frames", "x");
  r.scan_dir = scan;
  EXPECT_NE(message(r).find("no joint \"l_shoulder\""), std::string::npos) << message(r);
  // A legs' band with a part missing, or rows that are not the front view's.
  m = scan::readManifest(root_ / "scan");
  ASSERT_TRUE(m.body.contains("legs_width_px"));
  m.body.erase("legs_width_px");
  scan::writeManifest(scan, m);
  EXPECT_NE(message(r).find("no body parameter \"legs_width_px\""), std::string::npos)
      << message(r);
  m = scan::readManifest(root_ / "scan");
  m.body["legs_bottom_row_px"] = 5000;
  scan::writeManifest(scan, m);
  EXPECT_NE(message(r).find("legs_bottom_row_px are not rows of the front view"), std::string::npos)
      << message(r);
}

}  // namespace
}  // namespace bodybooth::motion
