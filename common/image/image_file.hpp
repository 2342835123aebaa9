// Image files read whole or not at all. A file cut short (a transfer or a disk that gave out)
// or damaged still decodes, with a grey or smeared remainder, through the usual decoders;
// here every fault the decoding library notices is an error that names the file and the
// fault, so that a broken file is never taken for a photograph of the booth.
#pragma once

#include <cstdint>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace bodybooth::image {

class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Channels { Colour, Unchanged };  // 8-bit BGR, or as stored (masks)

// Decodes an image file's bytes. JPEG through libjpeg with each of its warnings an error
// ("Premature end of JPEG file" for a truncated one, "Corrupt JPEG data: …"); PNG and
// anything else OpenCV reads through OpenCV (libpng checks every chunk's CRC and fails on
// missing data). Throws ImageFileError "<name>: <fault>".
cv::Mat decodeImage(std::span<const uint8_t> bytes, const std::string& name,
                    Channels channels = Channels::Colour);

// A file's bytes; throws ImageFileError naming it (missing, unreadable).
std::vector<uint8_t> readFileBytes(const std::filesystem::path& file);

// Reads and decodes a file; throws ImageFileError naming it (missing, unreadable, empty,
// truncated, corrupt, not an image).
cv::Mat readImage(const std::filesystem::path& file, Channels channels = Channels::Colour);

}  // namespace bodybooth::image
