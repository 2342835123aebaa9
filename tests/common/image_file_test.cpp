// Image files read whole or not at all: a whole JPEG decodes exactly as OpenCV decodes it; a
// truncated or corrupted JPEG or PNG, an empty, missing or foreign file is an error naming
// the file and the fault.
#include "common/image/image_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

namespace bodybooth::image {
namespace {
namespace fs = std::filesystem;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bodybooth-image-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The error readImage gives for `file`, or "" when it reads it.
  static std::string fault(const fs::path& file, Channels channels = Channels::Colour) {
    try {
      readImage(file, channels);
      return "";
    } catch (const ImageFileError& e) {
      return e.what();
    }
  }
  std::vector<uint8_t> bytes(const fs::path& file) { return readFileBytes(file); }
  fs::path write(const std::string& name, const std::vector<uint8_t>& data) {
    std::ofstream(dir_ / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(data.data()),
               static_cast<std::streamsize>(data.size()));
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(ImageFileTest, AWholeJpegDecodesAsOpenCvDecodesIt) {
  const fs::path file = kSample / "images/tpose_front.jpg";
  const cv::Mat ours = readImage(file);
  const cv::Mat theirs = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(ours.type(), CV_8UC3);
  ASSERT_EQ(ours.size(), theirs.size());
  EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0);
  // A grey JPEG stays grey when asked as stored, and becomes BGR when asked in colour.
  cv::Mat grey;
  cv::extractChannel(theirs, grey, 1);
  std::vector<uint8_t> encoded;
  cv::imencode(".jpg", grey, encoded);
  const fs::path g = write("grey.jpg", encoded);
  EXPECT_EQ(readImage(g, Channels::Unchanged).type(), CV_8UC1);
  EXPECT_EQ(readImage(g).type(), CV_8UC3);
}

TEST_F(ImageFileTest, ATruncatedJpegIsNamed) {
  std::vector<uint8_t> data = bytes(kSample / "images/tpose_front.jpg");
  data.resize(20000);
  const std::string why = fault(write("cut.jpg", data));
  EXPECT_NE(why.find("cut.jpg: damaged JPEG (Premature end of JPEG file)"), std::string::npos)
      << why;
}

TEST_F(ImageFileTest, ACorruptedJpegIsNamed) {
  std::vector<uint8_t> data = bytes(kSample / "images/tpose_front.jpg");
  // A stretch of the compressed data overwritten by a marker's bytes, as a damaged sector or
  // a bad copy leaves it.
  for (size_t i = data.size() / 2; i < data.size() / 2 + 64; i += 2) {
    data[i] = 0xFF;
    data[i + 1] = 0xD0 + static_cast<uint8_t>(i % 8);
  }
  const std::string why = fault(write("bad.jpg", data));
  EXPECT_NE(why.find("bad.jpg: damaged JPEG (Corrupt JPEG data"), std::string::npos) << why;
}

TEST_F(ImageFileTest, ATruncatedPngIsNamed) {
  std::vector<uint8_t> encoded;
  cv::Mat noise(240, 320, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::imencode(".png", noise, encoded);
  EXPECT_EQ(fault(write("whole.png", encoded)), "");
  encoded.resize(encoded.size() / 2);
  const std::string why = fault(write("cut.png", encoded));
  EXPECT_NE(why.find("cut.png: damaged PNG"), std::string::npos) << why;
}

TEST_F(ImageFileTest, EmptyMissingAndForeignFilesAreNamed) {
  EXPECT_NE(fault(write("empty.jpg", {})).find("empty.jpg: the file is empty"), std::string::npos);
  EXPECT_NE(fault(dir_ / "none.jpg").find("none.jpg: cannot open (No such file or directory)"),
            std::string::npos);
  const std::string text = "GIF89a? no, just text";
  const std::string why = fault(write("text.jpg", {text.begin(), text.end()}));
  EXPECT_NE(why.find("text.jpg: not an image file"), std::string::npos) << why;
}

}  // namespace
}  // namespace bodybooth::image
