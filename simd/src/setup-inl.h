// Set-up planes family: setup_planes, setupPlanes() of setup.h with the words of the three
// vertices' set-up records in lanes. Each plane is a word's lane: z, 1/w and each varying / w
// take the same few products, so a Phong triangle's ten planes (z, 1/w, position, normal,
// uv) are one AVX-512 vector of each product instead of ten scalar runs of them, and the
// results go out as Plane structs by one interleaving store.
#if defined(TESSERA_SIMD_SETUP_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_SETUP_INL_H_
#undef TESSERA_SIMD_SETUP_INL_H_
#else
#define TESSERA_SIMD_SETUP_INL_H_
#endif

#include <cstddef>

#include <hwy/highway.h>

#include "tessera/simd/setup.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

static_assert(offsetof(TriangleSetup, inv_w) == offsetof(TriangleSetup, z) + sizeof(Plane) &&
                  offsetof(TriangleSetup, attr) == offsetof(TriangleSetup, inv_w) + sizeof(Plane),
              "z, inv_w and attr[] are consecutive planes");

// The `count` words at p (any alignment), zeros in the lanes after them. Where the target
// has masked loads they touch nothing past those words: the next record is often on
// another cache line, which full loads fetched, more misses than the products saved.
template <class D>
HWY_INLINE hn::Vec<D> LoadWords(D d, const float* p, size_t count) {
  const auto mine = hn::FirstN(d, count);
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
  return hn::MaskedLoad(mine, d, p);  // vmaskmovps / AVX-512 masks: no alignment needed
#else
  return hn::IfThenElseZero(mine, hn::LoadU(d, p));  // within kSetupPlanesOverread
#endif
}

template <class D>
HWY_INLINE void SetupPlanesWith(D d, const float* const (&v)[3], uint32_t count, const PlaneDeltas& g,
                                TriangleSetup* t) {
  using V = hn::Vec<D>;
  const size_t n = hn::Lanes(d), words = size_t(count) + 2;  // from word 2 (z) on
  HWY_DASSERT((words + n - 1) / n * n <= kSetupPlanesWritten);
  const V dx1 = hn::Set(d, g.dx1), dy1 = hn::Set(d, g.dy1), dx2 = hn::Set(d, g.dx2), dy2 = hn::Set(d, g.dy2);
  const V inv_area = hn::Set(d, g.inv_area);
  // (From the record's address: the planes from z on as one float array.)
  float* out = reinterpret_cast<float*>(reinterpret_cast<char*>(t) + offsetof(TriangleSetup, z));
  for (size_t w = 0; w < words; w += n) {  // makePlane() per lane, in its order of operations
    const V a0 = LoadWords(d, v[0] + 2 + w, words - w);
    const V da1 = hn::Sub(LoadWords(d, v[1] + 2 + w, words - w), a0);
    const V da2 = hn::Sub(LoadWords(d, v[2] + 2 + w, words - w), a0);
    const V dadx = hn::Mul(hn::Sub(hn::Mul(da1, dy2), hn::Mul(da2, dy1)), inv_area);
    const V dady = hn::Mul(hn::Sub(hn::Mul(da2, dx1), hn::Mul(da1, dx2)), inv_area);
    hn::StoreInterleaved3(a0, dadx, dady, d, out + 3 * w);
  }
}

HWY_NOINLINE void SetupPlanes(const float* const (&v)[3], const uint8_t* slots, uint32_t count,
                              const PlaneDeltas& g, TriangleSetup* t) {
  // Whole vectors of planes go straight into t from t.z on (a temporary array and a copy cost
  // more: the copy's loads straddle the vector stores, which defeats store forwarding), the
  // narrowest vectors that hold them (Phong without uv: 8 words), up to kSetupPlanesWritten.
  const size_t words = size_t(count) + 2;
  if (words <= 4) SetupPlanesWith(hn::CappedTag<float, 4>(), v, count, g, t);
  else if (words <= 8) SetupPlanesWith(hn::CappedTag<float, 8>(), v, count, g, t);
  else SetupPlanesWith(hn::CappedTag<float, 16>(), v, count, g, t);
  // The varyings' planes are now attr[0 .. count - 1]. Slots ascend (slots[k] >= k), so
  // moving them to their slots from the last down never overwrites one still to move; with
  // the leading slots (position, normal, uv0: the usual Phong set) nothing moves.
  for (uint32_t k = count; k-- > 0 && slots[k] != k;) t->attr[slots[k]] = t->attr[k];
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_SETUP_INL_H_
