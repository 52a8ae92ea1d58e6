// The raster kernels: one set-up triangle into one tile, N pixels of a row per vector, and
// the deferred resolve that shades each visible pixel once.
//
//   coverage : coverage-inl.h (each row's covered interval, or blocks of rows for narrow
//              triangles; depth LESS against the tile); tiny triangles pixel by pixel
//   fragment : shadeFragment() of fragment.h per lane, in its exact order of operations —
//              interpolation (interp-inl.h), texture (texture-inl.h), lighting (shade-inl.h)
//   write    : colour and depth stored under the lane mask
#if defined(TESSERA_SIMD_RASTER_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_RASTER_INL_H_
#undef TESSERA_SIMD_RASTER_INL_H_
#else
#define TESSERA_SIMD_RASTER_INL_H_
#endif

#include <cstddef>

#include <hwy/highway.h>

#include "color-inl.h"
#include "coverage-inl.h"
#include "interp-inl.h"
#include "shade-inl.h"
#include "tessera/simd/fragment.h"
#include "texture-inl.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Pixels in blocks of kCols x kRows per vector (lane i: column i % kCols, row i / kCols),
// quad-aligned: each 2x2 quad of texture derivatives lies in one vector.
template <class D>
struct BlockShape {
  static constexpr int32_t kLanes = int32_t(hn::MaxLanes(D()));
  static constexpr int32_t kCols = kLanes >= 8 ? 4 : kLanes >= 4 ? 2 : 1;
  static constexpr int32_t kRows = kLanes / kCols;
  static constexpr int32_t kLog2Cols = kCols == 4 ? 2 : kCols == 2 ? 1 : 0;
  static constexpr bool kHoldsQuads = kCols >= 2 && kRows >= 2;
};

// The lanes of each lane's quad in a BlockShape block: [0] its top left, [1] the one to the
// right of that, [2] the one below it.
template <class D>
HWY_INLINE void QuadLanes(D d, hn::Vec<hn::RebindToSigned<D>> lanes[3]) {
  const hn::RebindToSigned<D> di;
  constexpr int32_t kCols = BlockShape<D>::kCols;
  lanes[0] = hn::And(LaneIota(di, 0), hn::Set(di, ~(kCols | 1)));
  lanes[1] = hn::Or(lanes[0], hn::Set(di, 1));
  lanes[2] = hn::Or(lanes[0], hn::Set(di, kCols));
  (void)d;
}

// What a fragment's shading takes from its triangle — the lighting D and S, where it samples
// the texture (uv and LOD), the vertex colour — made by the steps below in the order that
// ShadeSpan picks; each lane's operations are shadeFragment()'s whatever the order. (Zeros
// where a draw leaves a field unset: zeroing idioms cost nothing.)
template <class D>
struct FragmentPart {
  hn::Vec<D> dl[3], sl[3];  // diffuse and specular light (RGB)
  hn::Vec<D> u, v;          // texture coordinates (textured draws)
  hn::Vec<hn::RebindToSigned<D>> lod8;  // their LOD; a volume's r, as its bits (no LOD)
  hn::Vec<D> color[4];      // the kColor varyings (draws with vertex colours)
  explicit FragmentPart(D d)
      : dl{hn::Zero(d), hn::Zero(d), hn::Zero(d)}, sl{hn::Zero(d), hn::Zero(d), hn::Zero(d)}, u(hn::Zero(d)),
        v(hn::Zero(d)), lod8(hn::Zero(hn::RebindToSigned<D>())),
        color{hn::Zero(d), hn::Zero(d), hn::Zero(d), hn::Zero(d)} {}
};

// The lanes' uv (from varyings k, kProjected or not: fragmentUv) and LOD for texture `view`
// (fragmentTexel). quads_in_lanes: as in ShadeSpan.
template <bool kProjected, class D, class Tri>
HWY_INLINE void TextureCoords(D d, const Tri& tri, const Perspective<D, Tri>& at, const TextureView& view,
                              int32_t k, hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                              bool quads_in_lanes, hn::Vec<D>* u_out, hn::Vec<D>* v_out,
                              hn::Vec<hn::RebindToSigned<D>>* lod8_out) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using VI = hn::Vec<hn::RebindToSigned<D>>;
  VF u = at.varying(d, tri, size_t(k)), v = at.varying(d, tri, size_t(k + 1));
  if constexpr (kProjected) {
    const VF q = at.varying(d, tri, size_t(k + 2));
    u = hn::Div(u, q);
    v = hn::Div(v, q);
  }
  // The LOD, from the uv at the quad's corners, unless the sampler reads none: no mipmaps,
  // and the same filter for magnification and minification.
  const SamplerState& sampler = view.sampler;
  VI lod8 = hn::Zero(di);
  if (sampler.mip != MipMode::kNone || sampler.mag_linear != sampler.min_linear) {
    VF q00[2], q10[2], q01[2];
    if constexpr (BlockShape<D>::kHoldsQuads) {
      if (quads_in_lanes) {
        VI quad[3];
        QuadLanes(d, quad);
        VF* q[3] = {q00, q10, q01};
        for (int j = 0; j < 3; ++j) {
          const auto from = hn::IndicesFromVec(d, quad[j]);
          q[j][0] = hn::TableLookupLanes(u, from);
          q[j][1] = hn::TableLookupLanes(v, from);
        }
      }
    }
    if (!BlockShape<D>::kHoldsQuads || !quads_in_lanes) {
      const VI one = hn::Set(di, 1);
      const VI qx = hn::AndNot(one, px), qy = hn::AndNot(one, py);
      QuadUv<kProjected>(d, tri, k, qx, qy, q00);
      QuadUv<kProjected>(d, tri, k, hn::Add(qx, one), qy, q10);
      QuadUv<kProjected>(d, tri, k, qx, hn::Add(qy, one), q01);
    }
    const TexLevel& base = view.levels[0];
    lod8 = LodFixed8(d, hn::Sub(q10[0], q00[0]), hn::Sub(q10[1], q00[1]), hn::Sub(q01[0], q00[0]),
                     hn::Sub(q01[1], q00[1]), base.width, base.height);
  }
  *u_out = u;
  *v_out = v;
  *lod8_out = lod8;
}

// TextureCoords of projected draws, out of line (like MappedNormal, so that the other draws'
// resolve stays as it was: inlined, sphere 64 took 1-2 % longer).
template <class D, class Tri>
HWY_NOINLINE void ProjectedTextureCoords(D d, const Tri& tri, const Perspective<D, Tri>& at, const TextureView& view,
                                         int32_t k, hn::Vec<hn::RebindToSigned<D>> px,
                                         hn::Vec<hn::RebindToSigned<D>> py, bool quads_in_lanes, hn::Vec<D>* u,
                                         hn::Vec<D>* v, hn::Vec<hn::RebindToSigned<D>>* lod8) {
  TextureCoords<true>(d, tri, at, view, k, px, py, quads_in_lanes, u, v, lod8);
}

// A map's filtered texels (kChannels of RGBA) in the lanes in `pass`: sampled with its own
// uv set k and its own LOD, as the base colour texture is (normal and shininess maps).
template <size_t kChannels, class D, class Tri>
HWY_INLINE void SampleMap(D d, const Tri& tri, const Perspective<D, Tri>& at, const TextureView& map, int32_t k,
                          hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py, hn::Mask<D> pass,
                          bool quads_in_lanes, hn::Vec<hn::RebindToUnsigned<D>> texel[4]) {
  hn::Vec<D> u, v;
  hn::Vec<hn::RebindToSigned<D>> lod8;
  TextureCoords<false>(d, tri, at, map, k, px, py, quads_in_lanes, &u, &v, &lod8);
  SampleTexture<kChannels>(d, map, TexelDecode(map), u, v, lod8, pass, texel);
}

// Normal-mapped draws: the unit normals n of the lanes in `pass` perturbed by the map
// (perturbNormal). Out of line: inlined, its second fetch made every draw's resolve larger
// (one thread, draws without maps: sphere 64 and Duck 2 % slower).
template <class D, class Tri>
HWY_NOINLINE void MappedNormal(D d, const Tri& tri, const Perspective<D, Tri>& at, const DrawParams& p,
                               hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                               hn::Mask<D> pass, bool quads_in_lanes, hn::Vec<D> n[3]) {
  using VF = hn::Vec<D>;
  hn::Vec<hn::RebindToUnsigned<D>> texel[4];
  SampleMap<3>(d, tri, at, *p.normal_texture, p.normal_uv_varying, px, py, pass, quads_in_lanes, texel);
  const VF m[3] = {Unorm16ToFloat(d, texel[0]), Unorm16ToFloat(d, texel[1]), Unorm16ToFloat(d, texel[2])};
  VF tangent[4];
  for (int c = 0; c < 4; ++c) tangent[c] = at.varying(d, tri, size_t(kTangent + c));
  const VF geometric[3] = {n[0], n[1], n[2]};
  PerturbNormal(d, geometric, tangent, m, p.normal_scale, n);
}

// Phong lighting of draws with a shininess map: each lane's exponent from the map
// (mappedShininess). Out of line, as MappedNormal.
template <class D, class Tri>
HWY_NOINLINE void ShininessMappedLight(D d, const Tri& tri, const Perspective<D, Tri>& at, const DrawParams& p,
                                       hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                                       hn::Mask<D> pass, bool quads_in_lanes, const hn::Vec<D> pos[3],
                                       const hn::Vec<D> n[3], hn::Vec<D> dl[3], hn::Vec<D> sl[3]) {
  using VF = hn::Vec<D>;
  const TextureView& map = *p.shininess_texture;
  const int32_t k = p.shininess_uv_varying;
  hn::Vec<hn::RebindToUnsigned<D>> texel[4];
  if (p.shininess_channel == 3)
    SampleMap<4>(d, tri, at, map, k, px, py, pass, quads_in_lanes, texel);
  else
    SampleMap<3>(d, tri, at, map, k, px, py, pass, quads_in_lanes, texel);
  const VF m = Unorm16ToFloat(d, texel[p.shininess_channel]);
  const PowLanesOf<VF> pow{MappedShininess(d, p.lighting->shininess, m, p.shininess_bias, p.shininess_scale)};
  PhongLight(d, *p.lighting, pow, pos, n, dl, sl);
}

// D and S of the lanes in `pass` at pixels (px, py): flat, Gouraud or Phong. quads_in_lanes:
// as in ShadeSpan.
template <class D, class Tri>
HWY_INLINE void FragmentLight(D d, const Tri& tri, const Perspective<D, Tri>& at, const DrawParams& p,
                              const PowOf& pow, hn::Vec<hn::RebindToSigned<D>> px,
                              hn::Vec<hn::RebindToSigned<D>> py, hn::Mask<D> pass, bool quads_in_lanes,
                              FragmentPart<D>* f) {
  using VF = hn::Vec<D>;
  using MF = hn::Mask<D>;
  auto varying = [&](int k) { return at.varying(d, tri, size_t(k)); };
  switch (p.shading) {
    case ShadingMode::kFlat:
      for (int c = 0; c < 3; ++c) {
        f->dl[c] = tri.at(d, kOffFlatD + c);
        f->sl[c] = tri.at(d, kOffFlatS + c);
      }
      break;
    case ShadingMode::kGouraud: {
      // Lanes on back faces of double-sided materials take the flipped-normal lighting.
      const MF back = p.flip_back_normals ? tri.backFacing(d) : hn::FirstN(d, 0);
      const bool any_back = !hn::AllFalse(d, back), all_back = hn::AllTrue(d, back);
      for (int c = 0; c < 3; ++c) {
        if (!any_back) {
          f->dl[c] = varying(kGouraudFront + c);
          f->sl[c] = varying(kGouraudFront + 3 + c);
        } else if (all_back) {
          f->dl[c] = varying(kGouraudBack + c);
          f->sl[c] = varying(kGouraudBack + 3 + c);
        } else {
          f->dl[c] = hn::IfThenElse(back, varying(kGouraudBack + c), varying(kGouraudFront + c));
          f->sl[c] = hn::IfThenElse(back, varying(kGouraudBack + 3 + c), varying(kGouraudFront + 3 + c));
        }
      }
      break;
    }
    case ShadingMode::kPhong: {
      const VF pos[3] = {varying(kWorldPos), varying(kWorldPos + 1), varying(kWorldPos + 2)};
      VF n[3] = {varying(kNormal), varying(kNormal + 1), varying(kNormal + 2)};
      Normalize3(d, n);
      if (p.normal_texture) MappedNormal(d, tri, at, p, px, py, pass, quads_in_lanes, n);
      if (p.flip_back_normals) {
        const MF back = tri.backFacing(d);
        for (VF& c : n) c = hn::IfThenElse(back, hn::Neg(c), c);
      }
      if (p.shininess_texture)
        ShininessMappedLight(d, tri, at, p, px, py, pass, quads_in_lanes, pos, n, f->dl, f->sl);
      else
        PhongLight(d, *p.lighting, pow, pos, n, f->dl, f->sl);
      break;
    }
  }
}

// The lanes' uv and LOD (textured draws; kVolume: a volume's s, t, r) and vertex colours
// (kChannels of them). quads_in_lanes: as in ShadeSpan.
template <size_t kChannels, bool kVolume, class D, class Tri>
HWY_INLINE void FragmentInputs(D d, const Tri& tri, const Perspective<D, Tri>& at, const DrawParams& p,
                               hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                               bool quads_in_lanes, FragmentPart<D>* f) {
  auto varying = [&](int k) { return at.varying(d, tri, size_t(k)); };
  if constexpr (kVolume) {
    f->u = varying(p.uv_varying);
    f->v = varying(p.uv_varying + 1);
    f->lod8 = hn::BitCast(hn::RebindToSigned<D>(), varying(p.uv_varying + 2));
  } else if (p.texture && p.uv_projected)
    ProjectedTextureCoords(d, tri, at, *p.texture, p.uv_varying, px, py, quads_in_lanes, &f->u, &f->v, &f->lod8);
  else if (p.texture)
    TextureCoords<false>(d, tri, at, *p.texture, p.uv_varying, px, py, quads_in_lanes, &f->u, &f->v, &f->lod8);
  if (p.has_color)
    for (size_t c = 0; c < kChannels; ++c) f->color[c] = varying(kColor + int(c));
}

// The lanes' albedo (kChannels of RGBA): base colour x texel x vertex colour.
template <size_t kChannels, bool kVolume, class D>
HWY_INLINE void FragmentAlbedo(D d, const DrawParams& p, const FragmentPart<D>& f, hn::Mask<D> pass,
                               hn::Vec<D> albedo[4]) {
  const hn::RebindToUnsigned<D> du;
  for (int c = 0; c < 4; ++c) albedo[c] = hn::Set(d, p.base_color[c]);
  if (p.texture) {
    hn::Vec<decltype(du)> texel[4];
    if constexpr (kVolume)
      SampleVolume<kChannels>(d, *p.texture, TexelDecode(*p.texture), f.u, f.v, hn::BitCast(d, f.lod8), texel);
    else
      SampleTexture<kChannels>(d, *p.texture, TexelDecode(*p.texture), f.u, f.v, f.lod8, pass, texel);
    for (size_t c = 0; c < kChannels; ++c) albedo[c] = hn::Mul(albedo[c], Unorm16ToFloat(d, texel[c]));
  }
  if (p.has_color)
    for (size_t c = 0; c < kChannels; ++c) albedo[c] = hn::Mul(albedo[c], f.color[c]);
}

// The final colours: ambient + albedo x D + S, blended over dst (blended draws), encoded.
template <bool kOpaqueOnly, class D>
HWY_INLINE hn::Vec<hn::RebindToUnsigned<D>> FragmentColor(D d, const DrawParams& p, const FragmentPart<D>& f,
                                                          const hn::Vec<D> albedo[4],
                                                          hn::Vec<hn::RebindToUnsigned<D>> dst) {
  TESSERA_TAGS(D);
  using VF = hn::Vec<D>;
  using VU = hn::Vec<hn::RebindToUnsigned<D>>;
  VF color[3];
  for (int c = 0; c < 3; ++c) {
    color[c] = PhongCombine(d, p.ambient_ka[c], albedo[c], f.dl[c], f.sl[c]);
    if (!kOpaqueOnly && p.alpha_mode == AlphaMode::kBlend) {
      const VU old = hn::And(hn::ShiftRightSame(dst, 8 * c), hn::Set(du, 255u));
      const VF prev = p.srgb ? Unorm16ToFloat(d, hn::GatherIndex(du, colorTables().srgb_decode, hn::BitCast(di, old)))
                             : hn::Div(hn::ConvertTo(d, hn::BitCast(di, old)), hn::Set(d, 255.0f));
      const VF a = Clamp01(d, albedo[3]);
      color[c] = hn::Add(hn::Mul(Clamp01(d, color[c]), a), hn::Mul(prev, hn::Sub(hn::Set(d, 1.0f), a)));
    }
  }
  return PackRgb8(d, p.srgb, color);
}

template <bool kOpaqueOnly, bool kVolume, class D, class Tri>
HWY_INLINE hn::Mask<D> ShadeSpan(D d, const Tri& tri, const DrawParams& p, const PowOf& pow,
                                 hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                                 hn::Mask<D> pass, hn::Vec<hn::RebindToUnsigned<D>> dst,
                                 hn::Vec<hn::RebindToUnsigned<D>>* rgba, bool quads_in_lanes);

// ShadeSpan of draws with a volume texture: a separate instantiation, out of line, for
// forward shading only. Volume code in the resolve (a call, a branch, another field, or this
// instantiation behind a branch) made every draw's resolve 1-4 % slower (one thread: sphere
// 64, grid 1000, DamagedHelmet, Duck).
template <bool kOpaqueOnly, class D, class Tri>
HWY_NOINLINE hn::Mask<D> VolumeSpan(D d, const Tri& tri, const DrawParams& p, const PowOf& pow,
                                    hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                                    hn::Mask<D> pass, hn::Vec<hn::RebindToUnsigned<D>> dst,
                                    hn::Vec<hn::RebindToUnsigned<D>>* rgba, bool quads_in_lanes) {
  return ShadeSpan<kOpaqueOnly, true>(d, tri, p, pow, px, py, pass, dst, rgba, quads_in_lanes);
}

// shadeFragment() for the lanes in `pass` at pixels (px, py). Returns the lanes kept by the
// alpha test and their colours in *rgba (dst: the current colours). quads_in_lanes: the
// lanes are a BlockShape block, and each active lane's quad pixels are lanes evaluated with
// the lane's own triangle — their uv are then taken from those lanes instead of evaluated
// again (the same expressions at the same pixels, so the same bits). kOpaqueOnly: p is an
// opaque draw (the deferred resolve's spans), and the alpha test and blending are left out;
// the lighting then comes between the texture coordinates and the fetch, so that its
// arithmetic overlaps the LOD's and the texel addresses' chains of dependent operations
// (one thread, against the lighting after the fetch: Avocado -8 %, Duck and DamagedHelmet
// -5 %, BoxTextured -4 %), where forward shading lights only the lanes that the alpha test
// keeps. pow: PowOf(p.lighting->shininess) (read by Phong shading only). Draws of volume
// textures (p.volume) are shaded forward (never deferred: the resolve has no volume code), in
// their own instantiation, kVolume, out of line (VolumeSpan).
template <bool kOpaqueOnly, bool kVolume = false, class D, class Tri>
HWY_INLINE hn::Mask<D> ShadeSpan(D d, const Tri& tri, const DrawParams& p, const PowOf& pow,
                                 hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                                 hn::Mask<D> pass, hn::Vec<hn::RebindToUnsigned<D>> dst,
                                 hn::Vec<hn::RebindToUnsigned<D>>* rgba, bool quads_in_lanes) {
  if constexpr (!kVolume && !kOpaqueOnly) {
    if (p.volume) return VolumeSpan<kOpaqueOnly>(d, tri, p, pow, px, py, pass, dst, rgba, quads_in_lanes);
  }
  // The resolve shades opaque draws only (kOpaqueOnly), whose alpha nothing reads: texture
  // fetch and vertex colours skip that channel there.
  constexpr size_t kAlbedo = kOpaqueOnly ? 3 : 4;
  const Perspective<D, Tri> at(d, tri, px, LaneDy(d, tri, py));
  FragmentPart<D> f(d);
  FragmentInputs<kAlbedo, kVolume>(d, tri, at, p, px, py, quads_in_lanes, &f);
  if constexpr (kOpaqueOnly) FragmentLight(d, tri, at, p, pow, px, py, pass, quads_in_lanes, &f);
  hn::Vec<D> albedo[4];
  FragmentAlbedo<kAlbedo, kVolume>(d, p, f, pass, albedo);
  hn::Mask<D> keep = pass;
  if (!kOpaqueOnly && p.alpha_mode == AlphaMode::kMask)
    keep = hn::AndNot(hn::Lt(albedo[3], hn::Set(d, p.alpha_cutoff)), keep);
  if (hn::AllFalse(d, keep)) return keep;
  if constexpr (!kOpaqueOnly) FragmentLight(d, tri, at, p, pow, px, py, keep, quads_in_lanes, &f);
  *rgba = FragmentColor<kOpaqueOnly>(d, p, f, albedo, dst);
  return keep;
}

// ShadeSpan for blocks of several triangles, out of line: inlined into ResolveTile three
// times, ShadeSpan made GCC 12 take over 6 minutes on that function for SSSE3 alone.
template <class D, class Tri>
HWY_NOINLINE hn::Mask<D> ShadeMixedSpan(D d, const Tri& tri, const DrawParams& p, const PowOf& pow,
                                        hn::Vec<hn::RebindToSigned<D>> px, hn::Vec<hn::RebindToSigned<D>> py,
                                        hn::Mask<D> pass, hn::Vec<hn::RebindToUnsigned<D>> dst,
                                        hn::Vec<hn::RebindToUnsigned<D>>* rgba, bool quads_in_lanes) {
  return ShadeSpan<true>(d, tri, p, pow, px, py, pass, dst, rgba, quads_in_lanes);
}

// PowOf of the draws' lighting, made again only when a draw's lighting differs from the last.
class PowCache {
 public:
  const PowOf& operator()(const DrawParams& p) {
    if (p.lighting != of_ && p.lighting != nullptr) pow_ = PowOf(p.lighting->shininess), of_ = p.lighting;
    return pow_;
  }

 private:
  const LightingParams* of_ = nullptr;
  PowOf pow_{1.0f};
};

// Forward shading: colour written per fragment, in order (masked and blended draws).
template <class D>
HWY_NOINLINE void RasterTriangleWith(D d, const TriangleSetup& t, const DrawParams& p, const TileTarget& tile) {
  const hn::RebindToUnsigned<D> du;
  const bool blend = p.alpha_mode == AlphaMode::kBlend;
  const UniformTri<D> tri(t);
  PowCache pow;
  ForEachPassingSpan(d, t, tile, [&](auto px, int32_t py, auto pass, auto z, auto old_z, float* depth, size_t index) -> size_t {
    uint32_t* color = tile.color + index;
    const auto dst = hn::LoadU(du, color);
    hn::Vec<decltype(du)> rgba;
    const auto keep = ShadeSpan<false>(d, tri, p, pow(p), px, hn::Set(hn::RebindToSigned<D>(), py), pass, dst, &rgba, false);
    if (hn::AllFalse(d, keep)) return 0;
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, keep), rgba, dst), du, color);
    if (!blend) hn::StoreU(hn::IfThenElse(keep, z, old_z), d, depth);
    return hn::CountTrue(d, keep);
  });
}

// Deferred shading, first half: depth, and the visible triangle's record index per pixel.
template <class D>
HWY_NOINLINE void VisibilityTriangleWith(D d, const TriangleSetup& t, uint32_t record,
                                         const TileTarget& tile) {
  const hn::RebindToUnsigned<D> du;
  const auto id = hn::Set(du, record);
  ForEachPassingSpan(d, t, tile, [&](auto, int32_t, auto pass, auto z, auto old_z, float* depth, size_t index) -> size_t {
    uint32_t* ids = tile.ids + index;
    hn::StoreU(hn::IfThenElse(pass, z, old_z), d, depth);
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, pass), id, hn::LoadU(du, ids)), du, ids);
    return hn::CountTrue(d, pass);
  });
}

HWY_NOINLINE void RasterTriangle(const TriangleSetup& t, const DrawParams& p, const TileTarget& tile) {
  if (Narrow(t, tile)) RasterTriangleWith(hn::CappedTag<float, 4>(), t, p, tile);
  else RasterTriangleWith(hn::ScalableTag<float>(), t, p, tile);
}

#if HWY_MAX_BYTES >= 32
// Deferred shading, first half: blocks of R rows of Lanes(d) / R pixels (R > 1: triangles at
// most that wide). False when the triangle's edges need the row walk (see ForEachPassingBlock).
template <size_t R, class D>
HWY_NOINLINE bool VisibilityBlocks(D d, const TriangleSetup& t, uint32_t record, const TileTarget& tile,
                                   int32_t x_lo, int32_t y_lo, int32_t x_hi, int32_t y_hi) {
  const hn::RebindToUnsigned<D> du;
  const auto id = hn::Set(du, record);
  return ForEachPassingBlock<R>(d, t, tile, x_lo, y_lo, x_hi, y_hi,
                                [&](auto pass, auto z, auto old_z, size_t index, int32_t rows) -> size_t {
    const size_t stride = size_t(tile.stride);
    StoreBlock<R>(d, hn::IfThenElse(pass, z, old_z), tile.depth + index, stride, rows);
    const auto old_ids = LoadBlock<R>(du, tile.ids + index, stride, rows);
    StoreBlock<R>(du, hn::IfThenElse(hn::RebindMask(du, pass), id, old_ids), tile.ids + index, stride, rows);
    return hn::CountTrue(d, pass);
  });
}
#endif

// Bounding boxes of at most this many pixels are tested pixel by pixel. Since the block walk
// lost its branches on empty blocks it beats the pixel loop from 3 pixels on (one thread,
// Intel Xeon: Buggy 37.2 -> 33.7 ms, the bunny 10.8 -> 10.2 with 2 instead of 6); boxes of 1
// and 2 pixels (most of grid 1000's) stay faster pixel by pixel (with 0, grid 1000 took 10 %
// longer).
constexpr int32_t kScalarPixels = 2;

HWY_NOINLINE void VisibilityTriangle(const TriangleSetup& t, uint32_t record, const TileTarget& tile) {
  const hn::ScalableTag<float> d;
  const int32_t x_lo = t.min_x > tile.x0 ? t.min_x : tile.x0;
  const int32_t y_lo = t.min_y > tile.y0 ? t.min_y : tile.y0;
  const int32_t x_hi = t.max_x < tile.x0 + tile.width - 1 ? t.max_x : tile.x0 + tile.width - 1;
  const int32_t y_hi = t.max_y < tile.y0 + tile.height - 1 ? t.max_y : tile.y0 + tile.height - 1;
  if (x_lo > x_hi || y_lo > y_hi) return;
  // Boxes of one or two pixels (the bulk of the densest meshes) cost less pixel by pixel than
  // the set-up of any vector walk: the reference's own loop, which gives the same bits.
  if ((x_hi - x_lo + 1) * (y_hi - y_lo + 1) <= kScalarPixels) {
    const uint64_t shaded = visibilityPixels(t, record, tile, x_lo, y_lo, x_hi, y_hi);
    if (tile.pixels_shaded) *tile.pixels_shaded += shaded;
    return;
  }
#if HWY_MAX_BYTES >= 32
  // Narrow triangles: several rows per vector. Up to two vectors wide, one row per vector
  // with the edge functions per lane: there the row walk's divisions and its per-row branches
  // on each edge cost more than testing the box's empty lanes (one thread: Duck, sphere 64
  // and Avocado 6-16 % faster than with the row walk above a vector wide). Wider, the empty
  // lanes cost more: with four vectors, tile-sized triangles took 1.8x as long.
  const int32_t n = int32_t(hn::Lanes(d)), width = x_hi - x_lo + 1;
#if HWY_MAX_BYTES >= 64
  if (width <= n / 4 && VisibilityBlocks<4>(d, t, record, tile, x_lo, y_lo, x_hi, y_hi)) return;
#endif
  if (width <= n / 2 && width > n / 4 && VisibilityBlocks<2>(d, t, record, tile, x_lo, y_lo, x_hi, y_hi)) return;
  if (width <= 2 * n && width > n / 2 && VisibilityBlocks<1>(d, t, record, tile, x_lo, y_lo, x_hi, y_hi)) return;
#endif
  if (Narrow(t, tile)) VisibilityTriangleWith(hn::CappedTag<float, 4>(), t, record, tile);
  else VisibilityTriangleWith(d, t, record, tile);
}

// Blocks of more distinct triangles than this (of one draw) take their planes from gathers,
// or on AVX-512 from the lanes' records transposed; up to it, from broadcasts and blends.
#undef TESSERA_TRANSPOSED_TRI  // (this file is compiled once per target)
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
#define TESSERA_TRANSPOSED_TRI 1
constexpr int kMostSelected = 4;
#else
#define TESSERA_TRANSPOSED_TRI 0
constexpr int kMostSelected = SelectedTri<hn::ScalableTag<float>>::kMax;
#endif

// Shades every pixel with a recorded triangle, in BlockShape blocks (square ones hold fewer
// triangle edges than rows do: in dense meshes, more blocks of one triangle, fewer distinct
// triangles in the others). Full vectors across triangle boundaries: lanes take their own
// triangle's planes, and lanes of different draws are shaded one draw at a time.
HWY_NOINLINE void ResolveTile(const TriangleSetup* records, const uint32_t* record_draw,
                              const DrawParams* params, const TileTarget& tile) {
  const hn::ScalableTag<float> d;
  TESSERA_TAGS(decltype(d));
  using VI = hn::Vec<decltype(di)>;
  using VU = hn::Vec<decltype(du)>;
  using MF = hn::Mask<decltype(d)>;
  using Shape = BlockShape<decltype(d)>;
  constexpr int32_t kCols = Shape::kCols, kRows = Shape::kRows;
  const float* base = reinterpret_cast<const float*>(records);
  const VU none = hn::Set(du, kNoRecord);
  const size_t stride = size_t(tile.stride);
  const VI lane = LaneIota(di, 0);
  const VI col = hn::And(lane, hn::Set(di, kCols - 1)), row_of = hn::ShiftRight<Shape::kLog2Cols>(lane);
  PowCache pow;
  // Whether every lane to shade has its whole quad to shade, of its own triangle: then each
  // quad pixel was evaluated with that triangle (gathered or selected by its id).
  auto quadsOfOne = [&](VU ids, MF todo) {
    if constexpr (Shape::kHoldsQuads) {
      const VU mine = hn::IfThenElse(hn::RebindMask(du, todo), ids, none);
      VI quad[3];
      QuadLanes(d, quad);
      auto same = hn::Eq(mine, mine);
      for (const VI& j : quad)
        same = hn::And(same, hn::Eq(mine, hn::TableLookupLanes(mine, hn::IndicesFromVec(du, hn::BitCast(du, j)))));
      return hn::AllTrue(d, hn::Or(hn::RebindMask(d, same), hn::Not(todo)));
    }
    return false;
  };
  for (int32_t y = 0; y < tile.height; y += kRows) {
    const int32_t rows = tile.height - y < kRows ? tile.height - y : kRows;
    const MF rows_in = hn::RebindMask(d, hn::Lt(row_of, hn::Set(di, rows)));
    const VI py = hn::Add(row_of, hn::Set(di, tile.y0 + y));
    for (int32_t x = 0; x < tile.width; x += kCols) {
      const size_t at = size_t(y) * stride + size_t(x);
      const VU ids = LoadBlock<kRows>(du, tile.ids + at, stride, rows);
      const MF inside = hn::And(rows_in, hn::RebindMask(d, hn::Lt(col, hn::Set(di, tile.width - x))));
      MF todo = hn::And(inside, hn::RebindMask(d, hn::Not(hn::Eq(ids, none))));
      if (hn::AllFalse(d, todo)) continue;
      // Inactive lanes take the first active lane's record (any valid index will do).
      const uint32_t first = hn::ExtractLane(ids, size_t(hn::FindFirstTrue(d, todo)));
      const VI safe = hn::BitCast(di, hn::IfThenElse(hn::RebindMask(du, todo), ids, hn::Set(du, first)));
      const VI px = hn::Add(col, hn::Set(di, tile.x0 + x));
      VU color = LoadBlock<kRows>(du, tile.color + at, stride, rows);
      if (hn::AllTrue(d, hn::Or(hn::RebindMask(d, hn::Eq(ids, hn::Set(du, first))), hn::Not(todo)))) {
        // One triangle for the whole block (the common case inside big triangles): its
        // planes broadcast instead of gathered — the same values, far fewer loads — and
        // every lane, active or not, evaluated with them, so quads are always in lanes.
        VU rgba;
        const UniformTri<decltype(d)> tri(records[first]);
        const DrawParams& p = params[record_draw[first]];
        const MF keep = ShadeSpan<true>(d, tri, p, pow(p), px, py, todo, color, &rgba, Shape::kHoldsQuads);
        color = hn::IfThenElse(hn::RebindMask(du, keep), rgba, color);
      } else {
        const bool quads = quadsOfOne(ids, todo);
        const VI draw = tile.only_draw >= 0 ? hn::Set(di, tile.only_draw)
                                            : hn::BitCast(di, hn::GatherIndex(du, record_draw, safe));
#if !TESSERA_TRANSPOSED_TRI
        const GatheredTri<decltype(d)> tri{base, hn::Mul(safe, hn::Set(di, int32_t(kRecordFloats)))};
#endif
        while (!hn::AllFalse(d, todo)) {
          const int32_t k = hn::ExtractLane(draw, size_t(hn::FindFirstTrue(d, todo)));
          const MF here = hn::And(hn::RebindMask(d, hn::Eq(draw, hn::Set(di, k))), todo);
          VU rgba;
          // The distinct triangles of this draw's lanes: a few are selected, more gathered (on
          // AVX-512 transposed). Either way a lane's quad pixels of the same triangle were
          // evaluated with it.
          SelectedTri<decltype(d)> few;
          MF rest = here;
          while (!hn::AllFalse(d, rest) && few.count < kMostSelected) {
            const uint32_t id = hn::ExtractLane(ids, size_t(hn::FindFirstTrue(d, rest)));
            const MF mine = hn::RebindMask(d, hn::Eq(ids, hn::Set(du, id)));
            few.record[few.count] = base + size_t(id) * kRecordFloats;
            few.lanes[few.count++] = mine;
            rest = hn::AndNot(mine, rest);
          }
          MF keep;
          if (hn::AllFalse(d, rest)) {
            keep = ShadeMixedSpan(d, few, params[k], pow(params[k]), px, py, here, color, &rgba, quads);
          } else {
#if TESSERA_TRANSPOSED_TRI
            keep = ShadeMixedSpan(d, TransposedTri<decltype(d)>(base, safe), params[k], pow(params[k]), px, py, here,
                                  color, &rgba, quads);
#else
            keep = ShadeMixedSpan(d, tri, params[k], pow(params[k]), px, py, here, color, &rgba, quads);
#endif
          }
          color = hn::IfThenElse(hn::RebindMask(du, keep), rgba, color);
          todo = hn::AndNot(here, todo);
        }
      }
      StoreBlock<kRows>(du, color, tile.color + at, stride, rows);
      StoreBlock<kRows>(du, none, tile.ids + at, stride, rows);
    }
  }
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // TESSERA_SIMD_RASTER_INL_H_
