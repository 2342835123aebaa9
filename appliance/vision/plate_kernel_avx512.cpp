// The plate kernel for AVX-512 (F, BW, VL, VBMI): 16 pixels a step, compares into mask
// registers. Built with those flags (x86-64 only) and called only where the CPU has them
// (plate_kernel.cpp).
#include <immintrin.h>

#include "appliance/vision/plate_kernel_simd.hpp"

namespace bodybooth::vision::detail {
namespace {

// Byte 4i + j of the result is byte 3i + j of the pixels (j < 3); byte 4i + 3 is zeroed.
alignas(64) constexpr uint8_t kPixelBytes[64] = {
    0,  1,  2,  0,  3,  4,  5,  0,  6,  7,  8,  0,  9,  10, 11, 0,  12, 13, 14, 0,  15, 16,
    17, 0,  18, 19, 20, 0,  21, 22, 23, 0,  24, 25, 26, 0,  27, 28, 29, 0,  30, 31, 32, 0,
    33, 34, 35, 0,  36, 37, 38, 0,  39, 40, 41, 0,  42, 43, 44, 0,  45, 46, 47, 0};

struct Avx512 {
  using I = __m512i;
  using F = __m512;
  using M = __mmask16;
  static constexpr int kLanes = 16;
  static constexpr int kSpan = 16;  // the load is masked to the 48 bytes of the step

  // 16 BGR pixels, one per 32-bit lane as [b g r 0].
  static I loadPixels(const uint8_t* p) {
    const I x = _mm512_maskz_loadu_epi8(0x0000ffffffffffffULL, p);
    return _mm512_maskz_permutexvar_epi8(0x7777777777777777ULL, _mm512_load_si512(kPixelBytes), x);
  }
  static I set1i(int v) { return _mm512_set1_epi32(v); }
  static I andi(I a, I b) { return _mm512_and_si512(a, b); }
  // The zero-masked forms of shift and conversion: GCC 12's plain ones start from an
  // "undefined" register that -Wmaybe-uninitialized reports (GCC bug 105593).
  static I srli8(I a) { return _mm512_maskz_srli_epi32(0xffff, a, 8); }
  static I srli16(I a) { return _mm512_maskz_srli_epi32(0xffff, a, 16); }
  static I slli16(I a) { return _mm512_maskz_slli_epi32(0xffff, a, 16); }
  static I srai16(I a) { return _mm512_maskz_srai_epi32(0xffff, a, 16); }
  static I sub16(I a, I b) { return _mm512_sub_epi16(a, b); }
  static I dot(I a02, I b02, I a1, I b1) {
    return _mm512_add_epi32(_mm512_madd_epi16(a02, b02), _mm512_madd_epi16(a1, b1));
  }
  static F cvt(I a) { return _mm512_maskz_cvtepi32_ps(0xffff, a); }
  static F set1f(float v) { return _mm512_set1_ps(v); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }    // a·b + c
  static F fmsub(F a, F b, F c) { return _mm512_fmsub_ps(a, b, c); }    // a·b − c
  static F fnmadd(F a, F b, F c) { return _mm512_fnmadd_ps(a, b, c); }  // c − a·b
  static M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  static M andm(M a, M b) { return _kand_mask16(a, b); }
  static M orm(M a, M b) { return _kor_mask16(a, b); }
  static M andnotm(M a, M b) { return _kandn_mask16(a, b); }  // ¬a ∧ b
  static bool any(M m) { return m != 0; }
  static void storeMask(uint8_t* out, M m) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_movm_epi8(m));
  }
};

}  // namespace

int classifyPlateRowAvx512(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                           const PlateThresholds& t) {
  return classifyRow<Avx512>(frame, plate, out, n, t);
}

}  // namespace bodybooth::vision::detail
