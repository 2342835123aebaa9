// The plate form of the segmentation's per-pixel classification (see segmentation.hpp), one
// row at a time. Internal to the vision library: segment() and findSubjectRegion() call it,
// and its tests compare the kernels with each other.
//
// Three kernels decide alike (up to float rounding at a threshold): a portable loop written
// for the auto-vectoriser (it is what arm64 runs), and on x86-64 two hand-vectorised ones,
// AVX2 and AVX-512, that classifyPlateRow() picks at run time for the CPU it runs on.
#pragma once

#include <cstdint>
#include <vector>

namespace bodybooth::vision::detail {

// The booth-shadow discount needs a direction towards the booth colour that is not the
// expected colour itself: on the curtain (E ∥ booth colour) that direction is noise, and
// discounting along it would hide a dark subject. Below 15° between E and the booth colour
// there is no discount.
constexpr float kMinBoothSin2 = 0.067f;  // sin²(15°)
// A plate pixel darker than this (|E| in DN, squared) has no usable chromaticity or
// brightness ratio (sensor noise alone moves α anywhere); there the distance |F − E| is
// compared with the chromaticity threshold, which is what CD tends to as E → 0.
constexpr float kDarkPlate2 = 20.f * 20.f;

struct PlateThresholds {
  float booth[3] = {1.f, 0.f, 0.f};  // booth colour, unit vector, BGR
  float alpha_low = 0.5f;
  float alpha_high = 1.5f;
  float chroma2 = 64.f;  // chromaticity threshold squared (DN²)
  bool shadow = true;    // apply the booth-shadow discount
};

// Classifies n BGR pixels of `frame` against the same pixels of `plate`: out[i] = 255 for
// subject, 0 for background. The fastest kernel this CPU runs.
void classifyPlateRow(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                      const PlateThresholds& t);

// A kernel: classifies a prefix of the row and returns its length; the portable kernel does
// the whole row, the SIMD ones whole steps of their width (the rest is the portable one's).
using PlateKernel = int (*)(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                            const PlateThresholds& t);
struct NamedPlateKernel {
  const char* name;
  PlateKernel kernel;
};
// The kernels this CPU can run, fastest first; the last is the portable one.
const std::vector<NamedPlateKernel>& plateKernels();

}  // namespace bodybooth::vision::detail
