// The hand-vectorised plate kernel, written once over a SIMD traits type V and instantiated by
// plate_kernel_avx2.cpp and plate_kernel_avx512.cpp, each compiled for its instruction set.
// Everything here has internal linkage: code built for AVX-512 must not be merged with the
// same inline function of another file and then run on a CPU without it.
//
// The arithmetic is integer up to the dot products, with D = F − E:
//   E·E, D·E, D·D exactly (16-bit pairs multiplied and summed into 32 bits);
//   CD²·E·E = |D|²|E|² − (D·E)²  (= |F×E|², without the cancellation of |F|²|E|² − (F·E)²);
//   α < lo ⇔ D·E < (lo − 1) E·E, and likewise for hi;
// and the booth-shadow terms in float (the discount can cancel nearly all of a large CD, so
// the booth colour is not rounded), the discount itself only in steps with a plate colour away
// from the booth colour (the floor, not the curtain): elsewhere it never applies.
#pragma once

#include <cstdint>

#include "appliance/vision/plate_kernel.hpp"

namespace bodybooth::vision::detail {
namespace {

template <class V>
struct Constants {
  using I = typename V::I;
  using F = typename V::F;

  explicit Constants(const PlateThresholds& t)
      : low_words(V::set1i(0x00ff00ff)),
        low_byte(V::set1i(0xff)),
        booth0(V::set1f(t.booth[0])),
        booth1(V::set1f(t.booth[1])),
        booth2(V::set1f(t.booth[2])),
        alpha_low_m1(V::set1f(t.alpha_low - 1.f)),
        alpha_high_m1(V::set1f(t.alpha_high - 1.f)),
        chroma2(V::set1f(t.chroma2)),
        min_booth_sin2(V::set1f(kMinBoothSin2)),
        dark2(V::set1f(kDarkPlate2)),
        zero(V::set1f(0.f)) {}
  I low_words;  // per pixel lane [c0 c1 c2 0] → 16-bit pair [c0, c2]
  I low_byte;   // (lane >> 8) → [c1, 0]
  F booth0;
  F booth1;
  F booth2;
  F alpha_low_m1;
  F alpha_high_m1;
  F chroma2;
  F min_booth_sin2;
  F dark2;
  F zero;
};

// One step of V::kLanes pixels.
template <class V, bool kShadow>
inline typename V::M classifyStep(const uint8_t* frame, const uint8_t* plate,
                                  const Constants<V>& c) {
  using I = typename V::I;
  using F = typename V::F;
  using M = typename V::M;
  const I fp = V::loadPixels(frame);
  const I ep = V::loadPixels(plate);
  const I e02 = V::andi(ep, c.low_words);
  const I e1 = V::andi(V::srli8(ep), c.low_byte);
  const I d02 = V::sub16(V::andi(fp, c.low_words), e02);
  const I d1 = V::sub16(V::andi(V::srli8(fp), c.low_byte), e1);
  const F ee = V::cvt(V::dot(e02, e02, e1, e1));
  const F de = V::cvt(V::dot(d02, e02, d1, e1));
  const F dd = V::cvt(V::dot(d02, d02, d1, d1));
  const F excess = V::fnmadd(c.chroma2, ee, V::fmsub(ee, dd, V::mul(de, de)));  // (CD²−T²)·E·E
  M chroma = V::gt(excess, c.zero);
  if constexpr (kShadow) {
    // E·B from the channels: [c0, c2] pairs are the low and high halves of e02.
    const F eb = V::fmadd(
        V::cvt(V::srli16(e02)), c.booth2,
        V::fmadd(V::cvt(e1), c.booth1, V::mul(V::cvt(V::andi(e02, c.low_byte)), c.booth0)));
    const F uu = V::fnmadd(eb, eb, ee);  // |u|²·E·E, u: the booth colour orthogonal to E
    // Plate colours away from the booth colour (the floor, not the curtain): the branch
    // follows the plate, so it is predictable.
    const M away = V::ge(uu, V::mul(c.min_booth_sin2, ee));
    if (V::any(away)) {
      // D·B likewise, the 16-bit differences sign-extended.
      const F db = V::fmadd(V::cvt(V::srai16(d02)), c.booth2,
                            V::fmadd(V::cvt(V::srai16(V::slli16(d1))), c.booth1,
                                     V::mul(V::cvt(V::srai16(V::slli16(d02))), c.booth0)));
      const F ru = V::fmsub(db, ee, V::mul(de, eb));  // (r·u)·E·E, r = F − αE
      // Darker than the plate (α < 1), shifted towards the booth colour.
      const M discounted = V::andm(away, V::andm(V::lt(de, c.zero), V::gt(ru, c.zero)));
      // A discounted pixel stays subject if its CD without the part along u still exceeds T.
      const M kept = V::gt(V::mul(excess, uu), V::mul(ru, ru));
      chroma = V::andnotm(V::andnotm(kept, discounted), chroma);
    }
  }
  const M lit = V::orm(chroma, V::orm(V::lt(de, V::mul(c.alpha_low_m1, ee)),
                                      V::gt(de, V::mul(c.alpha_high_m1, ee))));
  const M dark = V::lt(ee, c.dark2);
  if (!V::any(dark)) {
    return lit;
  }
  return V::orm(V::andm(dark, V::gt(dd, c.chroma2)), V::andnotm(dark, lit));
}

template <class V, bool kShadow>
int classifyRow(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                const Constants<V>& c) {
  int i = 0;
  for (; i + V::kSpan <= n; i += V::kLanes)
    V::storeMask(out + i, classifyStep<V, kShadow>(frame + 3 * i, plate + 3 * i, c));
  return i;
}

template <class V>
int classifyRow(const uint8_t* frame, const uint8_t* plate, uint8_t* out, int n,
                const PlateThresholds& t) {
  const Constants<V> c(t);
  return t.shadow ? classifyRow<V, true>(frame, plate, out, n, c)
                  : classifyRow<V, false>(frame, plate, out, n, c);
}

}  // namespace
}  // namespace bodybooth::vision::detail
