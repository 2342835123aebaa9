// Whether a stored image or video keeps its colour at the resolution of its brightness.
// JPEG files and video streams often keep one colour (chroma) sample per 2 × 2 pixels
// (4:2:0) or per 2 × 1 (4:2:2). Decoded, such a frame has its colour smeared across every
// sharp edge while its brightness stays sharp; the silhouette refinement treats such frames
// differently (vision::SegmentationOptions::shade_allowance).
#pragma once

#include <cstdint>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <span>

namespace bodybooth::image {

// From a JPEG's frame header (baseline, extended, progressive or lossless): true when a
// colour component has fewer samples than the brightness one. False for anything else: a
// grey JPEG, another format, or bytes without a complete frame header (decoding them is
// where those are reported).
bool jpegChromaSubsampled(std::span<const uint8_t> bytes);

// A video decoder's pixel format, as the FourCC that OpenCV's CAP_PROP_CODEC_PIXEL_FORMAT
// gives (−1 or 0 when unknown): false only for 4:4:4 and RGB formats. Unknown counts as
// subsampled, as nearly all video is.
bool pixelFormatChromaSubsampled(int fourcc);

// An image file decoded as 8-bit BGR, with its chroma resolution. Throws ImageFileError
// (image_file.hpp) naming the file and what is wrong with it.
struct ColourImage {
  cv::Mat bgr;
  bool chroma_subsampled = false;
};
ColourImage readColourImage(const std::filesystem::path& file);

}  // namespace bodybooth::image
