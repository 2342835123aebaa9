// libFuzzer target: any byte stream decoded as a connection is read (link::readFrame): a
// header, then the body it announces, until the bytes run out. Decoding must return frames or
// throw WireError, nothing else; every frame returned must encode again within the limits.
#include <cstddef>
#include <cstdint>

#include "common/wire/frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodybooth::wire;
  Limits limits;
  limits.max_frame_bytes = 1u << 20;
  size_t at = 0;
  try {
    while (size - at >= kHeaderBytes) {
      const uint32_t length =
          decodeHeader(std::span<const uint8_t, kHeaderBytes>(data + at, kHeaderBytes), limits);
      if (size - at - kHeaderBytes < length)
        break;
      (void)encodeFrame(decodeBody({data + at + kHeaderBytes, length}));
      at += kHeaderBytes + length;
    }
  } catch (const WireError&) {
  }
  return 0;
}
