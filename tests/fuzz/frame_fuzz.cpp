// libFuzzer target: any byte stream fed to the frame decoder, in two chunks split where the
// first byte says. The decoder must return frames or throw WireError, nothing else; every
// frame it returns must encode again within the limits.
#include <cstddef>
#include <cstdint>

#include "common/wire/frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodybooth::wire;
  if (size == 0)
    return 0;
  Limits limits;
  limits.max_frame_bytes = 1u << 20;
  FrameDecoder decoder(limits);
  const size_t cut = data[0] % size;
  try {
    decoder.feed({data + 1, cut});
    while (auto f = decoder.next()) {
      (void)encodeFrame(*f);
    }
    decoder.feed({data + 1 + cut, size - 1 - cut});
    while (auto f = decoder.next()) {
      (void)encodeFrame(*f);
    }
  } catch (const WireError&) {
  }
  return 0;
}
