#include "appliance/vision/plate_kernel.hpp"

#include <algorithm>

namespace bodybooth::vision::detail {

#if defined(__x86_64__)
int classifyPlateRowAvx2(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                         const PlateThresholds& t);
int classifyPlateRowAvx512(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                           const PlateThresholds& t);
#endif

namespace {

// The portable kernel, for the auto-vectoriser (with -fno-trapping-math, set for this file):
// every test is multiplied through by E·E (and by the booth direction's squared length),
// which are positive, so there is no division. On x86-64 it is also built for SSE4.1 (the
// 8-bit to float conversion that baseline SSE2 lacks) for CPUs without AVX2.
#if defined(__x86_64__)
__attribute__((target_clones("sse4.1", "default")))
#endif
int classifyRowPortable(const uint8_t* __restrict f, const uint8_t* __restrict e,
                        uint8_t* __restrict out, int n, const PlateThresholds& t) {
  const float b0 = t.booth[0];
  const float b1 = t.booth[1];
  const float b2 = t.booth[2];
  const float alpha_low = t.alpha_low;
  const float alpha_high = t.alpha_high;
  const float t2 = t.chroma2;
  const float shadow = t.shadow ? 1.f : 0.f;
  for (int i = 0; i < n; ++i) {
    const float f0 = f[3 * i];
    const float f1 = f[3 * i + 1];
    const float f2 = f[3 * i + 2];
    const float e0 = e[3 * i];
    const float e1 = e[3 * i + 1];
    const float e2 = e[3 * i + 2];
    const float ee = std::max(e0 * e0 + e1 * e1 + e2 * e2, 1e-3f);
    const float fe = f0 * e0 + f1 * e1 + f2 * e2;
    const float ff = f0 * f0 + f1 * f1 + f2 * f2;
    const float eb = e0 * b0 + e1 * b1 + e2 * b2;
    const float fb = f0 * b0 + f1 * b1 + f2 * b2;
    const float cd2_ee = std::max(ff * ee - fe * fe, 0.f);   // CD² · E·E
    const float ru_ee = fb * ee - fe * eb;                   // (r·u) · E·E
    const float uu_ee = std::max(ee - eb * eb, 1e-6f * ee);  // |u|² · E·E
    const float discount = shadow * static_cast<float>(ru_ee > 0.f) *
                           static_cast<float>(fe < ee) *  // α < 1
                           static_cast<float>(uu_ee >= kMinBoothSin2 * ee);
    const bool chroma = (cd2_ee - t2 * ee) * uu_ee > discount * ru_ee * ru_ee;
    // The two decisions as 0/1 floats and the dark-plate choice between them as a float
    // select: GCC 12 vectorises that, but not a select between two boolean masks (which
    // had made this loop scalar, 6× slower).
    const float lit = static_cast<float>(chroma | (fe < alpha_low * ee) | (fe > alpha_high * ee));
    const float far = static_cast<float>(ff - 2.f * fe + ee > t2);  // |F − E|² > T²
    const float subject = ee < kDarkPlate2 ? far : lit;
    out[i] = static_cast<uint8_t>(255.f * subject);
  }
  return n;
}

std::vector<NamedPlateKernel> availableKernels() {
  std::vector<NamedPlateKernel> kernels;
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vbmi")) {
    kernels.push_back({"avx512", classifyPlateRowAvx512});
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    kernels.push_back({"avx2", classifyPlateRowAvx2});
  }
#endif
  kernels.push_back({"portable", classifyRowPortable});
  return kernels;
}

}  // namespace

const std::vector<NamedPlateKernel>& plateKernels() {
  static const std::vector<NamedPlateKernel> kernels = availableKernels();
  return kernels;
}

void classifyPlateRow(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                      const PlateThresholds& t) {
  static const PlateKernel fastest = plateKernels().front().kernel;
  const int done = fastest(frame, plate, out, n, t);
  if (done < n) {
    classifyRowPortable(frame + 3 * done, plate + 3 * done, out + done, n - done, t);
  }
}

}  // namespace bodybooth::vision::detail
