#include "common/image/chroma.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "common/image/image_file.hpp"

namespace bodybooth::image {
namespace {
namespace fs = std::filesystem;

// A JPEG's first segments written out by hand: start of image, a JFIF header, a quantisation
// table, then the frame header `sof` with three components whose sampling factors (H << 4 | V)
// are given, and the start of a scan.
std::vector<uint8_t> jpegHeader(uint8_t sof, uint8_t y, uint8_t cb, uint8_t cr) {
  std::vector<uint8_t> b = {0xFF, 0xD8};
  const std::vector<uint8_t> app0 = {0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0,
                                     1,    1,    0,    0,    1,   0,   1,   0,   0};
  b.insert(b.end(), app0.begin(), app0.end());
  b.insert(b.end(), {0xFF, 0xDB, 0x00, 0x43, 0x00});
  b.insert(b.end(), 64, 1);
  b.insert(b.end(), {0xFF, sof, 0x00, 0x11, 8, 0x03, 0xC0, 0x05, 0x00, 0x03});
  b.insert(b.end(), {1, y, 0, 2, cb, 1, 3, cr, 1});
  b.insert(b.end(), {0xFF, 0xDA, 0x00, 0x0C, 3, 1, 0, 2, 0x11, 3, 0x11, 0, 63, 0});
  return b;
}

TEST(ChromaTest, TheFrameHeaderSaysWhetherColourIsSubsampled) {
  EXPECT_FALSE(jpegChromaSubsampled(jpegHeader(0xC0, 0x11, 0x11, 0x11)));  // 4:4:4
  EXPECT_TRUE(jpegChromaSubsampled(jpegHeader(0xC0, 0x22, 0x11, 0x11)));   // 4:2:0
  EXPECT_TRUE(jpegChromaSubsampled(jpegHeader(0xC0, 0x21, 0x11, 0x11)));   // 4:2:2
  EXPECT_TRUE(jpegChromaSubsampled(jpegHeader(0xC2, 0x22, 0x11, 0x11)));   // progressive
  // Every component at 2 × 2 is the full resolution again.
  EXPECT_FALSE(jpegChromaSubsampled(jpegHeader(0xC0, 0x22, 0x22, 0x22)));
}

TEST(ChromaTest, TablesThatShareTheFrameHeadersMarkersAreSkipped) {
  // A Huffman table (C4) before the frame header, its bytes laid out like a 4:2:0 header.
  std::vector<uint8_t> b = jpegHeader(0xC0, 0x11, 0x11, 0x11);
  const std::vector<uint8_t> dht = {0xFF, 0xC4, 0x00, 0x11, 8, 0x03, 0xC0, 0x05, 0x00,
                                    0x03, 1,    0x22, 0,    2, 0x11, 1,    3,    0x11};
  b.insert(b.begin() + 2, dht.begin(), dht.end());
  EXPECT_FALSE(jpegChromaSubsampled(b));
}

TEST(ChromaTest, WhatIsNotAColourJpegIsFullColour) {
  EXPECT_FALSE(jpegChromaSubsampled({}));
  const std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  EXPECT_FALSE(jpegChromaSubsampled(png));
  // A grey JPEG: one component.
  std::vector<uint8_t> grey = jpegHeader(0xC0, 0x22, 0x11, 0x11);
  const size_t sof = 2 + 18 + 69;
  grey[sof + 3] = 0x0B;  // length 11
  grey[sof + 9] = 1;     // one component
  EXPECT_FALSE(jpegChromaSubsampled(grey));
}

// Truncated anywhere, or with bytes changed at random, a header never reads past its end
// (the sanitizer presets check that) and never claims subsampling it does not show.
TEST(ChromaTest, CutOrCorruptHeadersAreReadSafely) {
  const std::vector<uint8_t> full = jpegHeader(0xC0, 0x22, 0x11, 0x11);
  const size_t frame_end = 2 + 18 + 69 + 19;  // the frame header's last byte is before this
  for (size_t n = 0; n < full.size(); ++n) {
    const std::vector<uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_EQ(jpegChromaSubsampled(cut), n >= frame_end) << n << " bytes";
  }
  // Bytes changed anywhere: read within bounds. Changed after the frame header only: the
  // answer stays the header's.
  std::mt19937 rng(12);
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> b = full;
    for (int k = 0; k < 3; ++k)
      b[rng() % b.size()] = static_cast<uint8_t>(rng());
    (void)jpegChromaSubsampled(b);
    std::vector<uint8_t> tail = full;
    for (int k = 0; k < 3; ++k)
      tail[frame_end + rng() % (tail.size() - frame_end)] = static_cast<uint8_t>(rng());
    EXPECT_TRUE(jpegChromaSubsampled(tail));
  }
}

TEST(ChromaTest, FilesAreDecodedWithTheirChroma) {
  const fs::path dir =
      fs::temp_directory_path() / ("bodybooth-chroma-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  cv::Mat image(48, 64, CV_8UC3, cv::Scalar(180, 80, 40));
  image(cv::Rect(10, 10, 20, 20)).setTo(cv::Scalar(60, 120, 200));
  ASSERT_TRUE(cv::imwrite((dir / "a.jpg").string(), image));  // OpenCV writes 4:2:0
  ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), image));
  const ColourImage jpeg = readColourImage(dir / "a.jpg");
  EXPECT_EQ(jpeg.bgr.size(), image.size());
  EXPECT_TRUE(jpeg.chroma_subsampled);
  const ColourImage png = readColourImage(dir / "a.png");
  EXPECT_EQ(cv::norm(png.bgr, image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(png.chroma_subsampled);
  // The bundled sample's renders keep their colour at full resolution (4:4:4).
  const ColourImage sample =
      readColourImage(fs::path(BODYBOOTH_SAMPLE_DIR) / "images/tpose_front.jpg");
  EXPECT_FALSE(sample.bgr.empty());
  EXPECT_FALSE(sample.chroma_subsampled);
  // Missing, or not an image: an error naming the file.
  EXPECT_THROW(readColourImage(dir / "missing.jpg"), ImageFileError);
  std::ofstream(dir / "text.jpg") << "not an image";
  EXPECT_THROW(readColourImage(dir / "text.jpg"), ImageFileError);
  fs::remove_all(dir);
}

TEST(ChromaTest, VideoPixelFormats) {
  auto fourcc = [](const char* c) {
    return static_cast<int>(static_cast<unsigned>(c[0]) | static_cast<unsigned>(c[1]) << 8 |
                            static_cast<unsigned>(c[2]) << 16 | static_cast<unsigned>(c[3]) << 24);
  };
  EXPECT_TRUE(pixelFormatChromaSubsampled(fourcc("I420")));  // what FFmpeg's MJPEG decodes to
  EXPECT_TRUE(pixelFormatChromaSubsampled(fourcc("Y42B")));
  EXPECT_TRUE(pixelFormatChromaSubsampled(fourcc("YUY2")));
  EXPECT_FALSE(pixelFormatChromaSubsampled(fourcc("I444")));
  EXPECT_FALSE(pixelFormatChromaSubsampled(fourcc("444P")));
  EXPECT_FALSE(pixelFormatChromaSubsampled(fourcc("BGR\x18")));
  EXPECT_FALSE(pixelFormatChromaSubsampled(fourcc("RGBA")));
  EXPECT_TRUE(pixelFormatChromaSubsampled(-1));  // unknown: as nearly all video
  EXPECT_TRUE(pixelFormatChromaSubsampled(0));
}

}  // namespace
}  // namespace bodybooth::image
