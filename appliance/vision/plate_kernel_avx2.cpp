// The plate kernel for AVX2 + FMA: 8 pixels a step. Built with -mavx2 -mfma (x86-64 only)
// and called only where the CPU has both (plate_kernel.cpp).
#include <immintrin.h>

#include "appliance/vision/plate_kernel_simd.hpp"

namespace bodybooth::vision::detail {
namespace {

struct Avx2 {
  using I = __m256i;
  using F = __m256;
  using M = __m256;  // all-ones lanes
  static constexpr int kLanes = 8;
  static constexpr int kSpan = 10;  // a step reads 28 bytes: 9⅓ pixels

  // 8 BGR pixels, one per 32-bit lane as [b g r 0].
  static I loadPixels(const uint8_t* p) {
    const I x = _mm256_loadu2_m128i(reinterpret_cast<const __m128i*>(p + 12),
                                    reinterpret_cast<const __m128i*>(p));
    return _mm256_shuffle_epi8(
        x, _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1, 0, 1, 2, -1, 3, 4,
                            5, -1, 6, 7, 8, -1, 9, 10, 11, -1));
  }
  static I set1i(int v) { return _mm256_set1_epi32(v); }
  static I andi(I a, I b) { return _mm256_and_si256(a, b); }
  static I srli8(I a) { return _mm256_srli_epi32(a, 8); }
  static I srli16(I a) { return _mm256_srli_epi32(a, 16); }
  static I slli16(I a) { return _mm256_slli_epi32(a, 16); }
  static I srai16(I a) { return _mm256_srai_epi32(a, 16); }
  static I sub16(I a, I b) { return _mm256_sub_epi16(a, b); }
  static I dot(I a02, I b02, I a1, I b1) {
    return _mm256_add_epi32(_mm256_madd_epi16(a02, b02), _mm256_madd_epi16(a1, b1));
  }
  static F cvt(I a) { return _mm256_cvtepi32_ps(a); }
  static F set1f(float v) { return _mm256_set1_ps(v); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }    // a·b + c
  static F fmsub(F a, F b, F c) { return _mm256_fmsub_ps(a, b, c); }    // a·b − c
  static F fnmadd(F a, F b, F c) { return _mm256_fnmadd_ps(a, b, c); }  // c − a·b
  static M lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static M andm(M a, M b) { return _mm256_and_ps(a, b); }
  static M orm(M a, M b) { return _mm256_or_ps(a, b); }
  static M andnotm(M a, M b) { return _mm256_andnot_ps(a, b); }  // ¬a ∧ b
  static bool any(M m) { return _mm256_movemask_ps(m) != 0; }
  static void storeMask(uint8_t* out, M m) {
    const I lanes = _mm256_castps_si256(m);
    const __m128i words =
        _mm_packs_epi32(_mm256_castsi256_si128(lanes), _mm256_extracti128_si256(lanes, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), _mm_packs_epi16(words, words));
  }
};

}  // namespace

int classifyPlateRowAvx2(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                         const PlateThresholds& t) {
  return classifyRow<Avx2>(frame, plate, out, n, t);
}

}  // namespace bodybooth::vision::detail
