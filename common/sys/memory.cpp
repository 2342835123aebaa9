#include "common/sys/memory.hpp"

#include <malloc.h>

namespace bodybooth::sys {

void retainFreedMemory() {
  constexpr int kMmapThreshold = 256 << 20;  // blocks below 256 MiB come from the heap
  constexpr int kTrimThreshold = 512 << 20;  // and the heap is not trimmed below 512 MiB free
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
}

}  // namespace bodybooth::sys
