// Process-wide memory settings for the programs (not for libraries to call).
#pragma once

namespace bodybooth::sys {

// Keeps freed heap memory in the process instead of returning it to the kernel: glibc maps
// every large block (a frame, a mask) fresh and unmaps it on free, so each frame would fault
// in its pages again — several milliseconds per megabyte on some kernels and sandboxes. Call
// once at the start of main(), before any thread starts. Costs the peak working set staying
// resident, which a booth computer processing one scan at a time wants anyway.
void retainFreedMemory();

}  // namespace bodybooth::sys
