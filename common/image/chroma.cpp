#include "common/image/chroma.hpp"

#include "common/image/image_file.hpp"

#include <array>
#include <string_view>
#include <vector>

namespace bodybooth::image {

bool jpegChromaSubsampled(std::span<const uint8_t> bytes) {
  const size_t n = bytes.size();
  if (n < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8)
    return false;  // no start-of-image marker
  size_t i = 2;
  while (i + 4 <= n) {
    if (bytes[i] != 0xFF)
      return false;  // not at a marker: not a JPEG this reader follows
    const uint8_t marker = bytes[i + 1];
    if (marker == 0xFF) {  // fill byte before a marker
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // TEM, RSTn: no length
      i += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA)
      return false;  // end of image or start of scan before any frame header
    const size_t length = static_cast<size_t>(bytes[i + 2]) << 8 | bytes[i + 3];
    if (length < 2 || i + 2 + length > n)
      return false;  // a segment that runs past the end
    // SOF0–SOF15, except DHT (C4), JPG (C8) and DAC (CC), which share the range.
    const bool frame_header =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame_header) {
      // P, Y (2), X (2), Nf, then Nf × (C, H << 4 | V, Tq).
      const size_t start = i + 4;
      if (length < 8)
        return false;
      const size_t components = bytes[start + 5];
      if (components < 3 || length < 8 + 3 * components)
        return false;
      const uint8_t luma = bytes[start + 7];
      for (size_t c = 1; c < components; ++c) {
        const uint8_t factors = bytes[start + 7 + 3 * c];
        if ((factors >> 4) < (luma >> 4) || (factors & 0x0F) < (luma & 0x0F))
          return true;
      }
      return false;
    }
    i += 2 + length;
  }
  return false;
}

bool pixelFormatChromaSubsampled(int fourcc) {
  if (fourcc <= 0)
    return true;
  std::array<char, 4> code{};
  for (size_t k = 0; k < code.size(); ++k)
    code[k] = static_cast<char>((static_cast<unsigned>(fourcc) >> (8 * k)) & 0xFF);
  const std::string_view s(code.data(), code.size());
  if (s.find("444") != std::string_view::npos)
    return false;
  for (const std::string_view rgb : {"RGB", "BGR", "ARGB", "ABGR", "0RGB", "0BGR"}) {
    if (s.substr(0, rgb.size()) == rgb)
      return false;
  }
  return true;
}

ColourImage readColourImage(const std::filesystem::path& file) {
  const std::vector<uint8_t> bytes = readFileBytes(file);
  ColourImage out;
  out.bgr = decodeImage(bytes, file.string());
  out.chroma_subsampled = jpegChromaSubsampled(bytes);
  return out;
}

}  // namespace bodybooth::image
