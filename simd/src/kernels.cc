// The one translation unit that compiles every kernel family for every attainable Highway
// target (foreach_target), and the dispatch tables that pick them.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels.cc"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "cull-inl.h"
#include "raster-inl.h"
#include "setup-inl.h"
#include "store-inl.h"
#include "tessera/simd/dispatch.h"
#include "vertex-inl.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {

using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;

void PowArray(const float* x, float n, float* out, size_t count) {
  const DF d;
  const size_t lanes = hn::Lanes(d);
  const PowOf pow(n);
  size_t i = 0;
  for (; i + lanes <= count; i += lanes) hn::StoreU(pow(d, hn::LoadU(d, x + i)), d, out + i);
  for (; i < count; ++i) out[i] = hn::GetLane(pow(d, hn::Set(d, x[i])));
}

void PowLanesArray(const float* x, const float* n, float* out, size_t count) {
  const DF d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  for (; i + lanes <= count; i += lanes) hn::StoreU(PowLanes(d, hn::LoadU(d, x + i), hn::LoadU(d, n + i)), d, out + i);
  for (; i < count; ++i) out[i] = hn::GetLane(PowLanes(d, hn::Set(d, x[i]), hn::Set(d, n[i])));
}

template <class F>
void MapArray(const float* x, float* out, size_t count, F f) {
  const DF d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  for (; i + lanes <= count; i += lanes) hn::StoreU(f(d, hn::LoadU(d, x + i)), d, out + i);
  for (; i < count; ++i) out[i] = hn::GetLane(f(d, hn::Set(d, x[i])));
}

void Log2Array(const float* x, float* out, size_t count) {
  MapArray(x, out, count, [](DF d, VF v) { return Log2(d, v); });
}
void Exp2Array(const float* x, float* out, size_t count) {
  MapArray(x, out, count, [](DF d, VF v) { return Exp2(d, v); });
}
void Unorm16Array(const uint32_t* x, float* out, size_t count) {
  const DF d;
  const hn::RebindToUnsigned<DF> du;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  for (; i + lanes <= count; i += lanes) hn::StoreU(Unorm16ToFloat(d, hn::LoadU(du, x + i)), d, out + i);
  for (; i < count; ++i) out[i] = hn::GetLane(Unorm16ToFloat(d, hn::Set(du, x[i])));
}
int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <array>

#include <hwy/cache_control.h>

namespace tessera::simd {

HWY_EXPORT(RasterTriangle);
HWY_EXPORT(VisibilityTriangle);
HWY_EXPORT(ResolveTile);
HWY_EXPORT(CullTriangles);
HWY_EXPORT(SetupTriangles);
HWY_EXPORT(StoreRow);
HWY_EXPORT(InterpolateRow);
HWY_EXPORT(SampleArray);
HWY_EXPORT(SampleVolumeArray);
HWY_EXPORT(ShadeArray);
HWY_EXPORT(TransformVertices);
HWY_EXPORT(IndicesBelow);
HWY_EXPORT(PowArray);
HWY_EXPORT(PowLanesArray);
HWY_EXPORT(Log2Array);
HWY_EXPORT(Exp2Array);
HWY_EXPORT(Unorm16Array);
HWY_EXPORT(CompiledTarget);

namespace {

// Index of a target's entry in the HWY_EXPORT tables (the layout of hwy/highway.h: 0 is the
// chooser, then one per dynamic target, then the SCALAR/EMU128 fallback).
size_t tableIndex(int64_t target) {
  const int64_t shifted = HWY_CHOSEN_TARGET_SHIFT(target);
  if (shifted == 0) return HWY_MAX_DYNAMIC_TARGETS + 1;
  return size_t(__builtin_ctzll(uint64_t(shifted)));
}

struct Table {
  std::array<Kernels, 64> by_bit{};
  std::array<bool, 64> present{};
  Table() {
    for (int bit = 0; bit < 63; ++bit) {
      const int64_t target = int64_t(1) << bit;
      if (!(HWY_TARGETS & target)) continue;
      const size_t i = tableIndex(target);
      Kernels k;
      k.target = target;
      k.name = hwy::TargetName(target);
      k.raster_triangle = HWY_DISPATCH_TABLE(RasterTriangle)[i];
      k.visibility_triangle = HWY_DISPATCH_TABLE(VisibilityTriangle)[i];
      k.resolve_tile = HWY_DISPATCH_TABLE(ResolveTile)[i];
      k.cull_triangles = HWY_DISPATCH_TABLE(CullTriangles)[i];
      k.setup_triangles = HWY_DISPATCH_TABLE(SetupTriangles)[i];
      k.store_row = HWY_DISPATCH_TABLE(StoreRow)[i];
      k.interpolate_row = HWY_DISPATCH_TABLE(InterpolateRow)[i];
      k.sample_array = HWY_DISPATCH_TABLE(SampleArray)[i];
      k.volume_array = HWY_DISPATCH_TABLE(SampleVolumeArray)[i];
      k.shade_array = HWY_DISPATCH_TABLE(ShadeArray)[i];
      k.transform_vertices = HWY_DISPATCH_TABLE(TransformVertices)[i];
      k.indices_below = HWY_DISPATCH_TABLE(IndicesBelow)[i];
      k.pow_array = HWY_DISPATCH_TABLE(PowArray)[i];
      k.pow_lanes_array = HWY_DISPATCH_TABLE(PowLanesArray)[i];
      k.log2_array = HWY_DISPATCH_TABLE(Log2Array)[i];
      k.exp2_array = HWY_DISPATCH_TABLE(Exp2Array)[i];
      k.unorm16_array = HWY_DISPATCH_TABLE(Unorm16Array)[i];
      k.compiled_target = HWY_DISPATCH_TABLE(CompiledTarget)[i];
      if (!k.raster_triangle || !k.visibility_triangle || !k.resolve_tile || !k.cull_triangles || !k.setup_triangles || !k.store_row ||
          !k.interpolate_row || !k.sample_array || !k.shade_array || !k.transform_vertices || !k.indices_below ||
          !k.compiled_target)
        continue;
      by_bit[bit] = k;
      present[bit] = true;
    }
  }
};

const Table& table() {
  static const Table t;
  return t;
}

int bitOf(int64_t target) {
  return (target > 0 && (target & (target - 1)) == 0) ? __builtin_ctzll(uint64_t(target)) : -1;
}

}  // namespace

const Kernels* kernelsFor(int64_t target) {
  const int bit = bitOf(target);
  if (bit < 0 || !table().present[bit]) return nullptr;
  if (!(hwy::SupportedTargets() & target)) return nullptr;
  return &table().by_bit[bit];
}

std::vector<int64_t> compiledTargets() {
  std::vector<int64_t> r;
  for (int bit = 0; bit < 63; ++bit)  // lower bits are the better targets on x86
    if (table().present[bit]) r.push_back(int64_t(1) << bit);
  return r;
}

std::vector<int64_t> availableTargets() {
  std::vector<int64_t> r;
  for (int64_t t : compiledTargets())
    if (hwy::SupportedTargets() & t) r.push_back(t);
  return r;
}

const Kernels& bestKernels() {
  static const Kernels* best = kernelsFor(availableTargets().front());
  return *best;
}

const char* targetName(int64_t target) { return hwy::TargetName(target); }

void streamFence() { hwy::FlushStream(); }

}  // namespace tessera::simd
#endif  // HWY_ONCE
