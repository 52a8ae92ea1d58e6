// Frame tests: the fast path (binned tiles, SIMD kernels) against the reference renderer,
// compared byte for byte — colour bytes, depth bits, the bytes of row padding, the coverage
// counts and the counters of RenderStats — on every instruction set this build and CPU have.
//
//   ProceduralFrames/*  makeDemoScene, makePeerSphere(16, 64), makePeerGrid(8, 100) x shading x
//                       filter x sRGB x forced samplers x tile size x framebuffer size (odd sizes
//                       for partial tiles and row ends), BGRA8 and padded strides in between.
//                       Default build: every shading x filter pair once per scene, the other
//                       axes rotated so that every isa meets every value; long: the full product.
//   GltfFrames/*        every model under <shared>/assets (the .glb when a model has several
//                       variants, glTF-Draco skipped) at 480x270, auto camera + light at the eye,
//                       shading x file/forced samplers x cull auto/none (default: a covering
//                       third of the combinations per isa; long: all), BGRA8 once, padding once;
//                       with cull none, the roughness textures as shininess maps (file samplers)
//                       or the built-in wood volume as every base colour (forced samplers).
//   Threads/*           thread counts 1..16 against the reference
//   RandomScenes/*      seeded random scenes: clipped, tiny, huge (+-1e7), overlapping and
//                       degenerate triangles, random textures/samplers/alpha modes/cameras/lights.
//                       TESSERA_RANDOM_SEED=<n> runs that one seed only.
//   LargeFrames.*       1921x1081 and 1920x1080 frames (streamed rows; BGRA8 at an odd byte).
//   Coverage.*          RenderOptions::coverage_count arrays of both paths.
//
// The same file builds fast_path_test (default label) and fast_path_long_test
// (TESSERA_FAST_PATH_LONG=1, label "long"). A failure names the case (scene, seed, isa,
// options) and the first differing pixel with both values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <ostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/gltf.h"
#include "tessera/render.h"
#include "tessera/scene.h"

#ifndef TESSERA_FAST_PATH_LONG
#define TESSERA_FAST_PATH_LONG 0
#endif

namespace tessera {

// Test names and ctest listings show the instruction set by name.
void PrintTo(Isa isa, std::ostream* os) { *os << isaName(isa); }

namespace {

constexpr bool kLong = TESSERA_FAST_PATH_LONG != 0;

// ---------------------------------------------------------------------------------------------
// Rendering into a framebuffer of a given shape, and comparing two of them

struct Target {
  int width = 64;
  int height = 48;
  PixelFormat format = PixelFormat::kRGBA8;
  size_t color_pad = 0;  // bytes past 4 * width in each colour row
  size_t depth_pad = 0;  // bytes past 4 * width in each depth row (a multiple of 4)
  size_t color_offset = 0;  // 0..3: the colour buffer starts this many bytes into its allocation
  bool depth = true;        // false: FramebufferView::depth is null
  bool coverage = false;
};

struct Output {
  Status status;
  RenderStats stats;
  Target target;
  size_t row_stride = 0, depth_stride = 0;
  std::vector<uint8_t> color;
  std::vector<uint8_t> depth;  // the float rows as bytes, padding included
  std::vector<uint32_t> coverage;
};

constexpr uint8_t kColorSentinel = 0x5A;  // what the buffers hold before render()
constexpr uint8_t kDepthSentinel = 0xC3;

Output renderFrame(const Scene& scene, const Camera& camera, RenderOptions o, const Target& t) {
  Output r;
  r.target = t;
  r.row_stride = size_t(t.width) * 4 + t.color_pad;
  r.depth_stride = size_t(t.width) * 4 + t.depth_pad;
  r.color.assign(r.row_stride * t.height + t.color_offset, kColorSentinel);
  r.depth.assign(r.depth_stride * t.height + 4, kDepthSentinel);
  FramebufferView fb;
  fb.color = r.color.data() + t.color_offset;
  fb.width = t.width;
  fb.height = t.height;
  fb.row_stride = r.row_stride;
  fb.format = t.format;
  fb.depth = t.depth ? reinterpret_cast<float*>(r.depth.data()) : nullptr;
  fb.depth_row_stride = t.depth ? r.depth_stride : 0;
  if (t.coverage) {
    r.coverage.assign(size_t(t.width) * t.height, 0u);
    o.coverage_count = r.coverage.data();
  } else {
    o.coverage_count = nullptr;
  }
  r.status = render(scene, camera, o, fb, &r.stats);
  return r;
}

const char* shadingName(Shading s) {
  return s == Shading::kFlat ? "flat" : s == Shading::kGouraud ? "gouraud" : "phong";
}
const char* filterName(FilterOverride f) {
  switch (f) {
    case FilterOverride::kFile: return "file";
    case FilterOverride::kNearest: return "nearest";
    case FilterOverride::kBilinear: return "bilinear";
    case FilterOverride::kTrilinear: return "trilinear";
  }
  return "?";
}
const char* cullName(CullMode c) {
  return c == CullMode::kAuto ? "auto" : c == CullMode::kBack ? "back" : "none";
}

std::string describe(const RenderOptions& o, const Target& t) {
  std::ostringstream s;
  s << "isa=" << isaName(o.isa) << " tile=" << o.tile_size << " shading=" << shadingName(o.shading)
    << " filter=" << filterName(o.filter) << " forced=" << o.force_repeat_trilinear
    << " srgb=" << o.srgb << " cull=" << cullName(o.cull) << " ka/kd/ks/n=" << o.phong.ka << "/"
    << o.phong.kd << "/" << o.phong.ks << "/" << o.phong.shininess << " fb=" << t.width << "x"
    << t.height << (t.format == PixelFormat::kBGRA8 ? " bgra8" : " rgba8")
    << " color_pad=" << t.color_pad << " depth_pad=" << t.depth_pad << " color_offset=" << t.color_offset
    << " depth=" << t.depth << " coverage=" << t.coverage;
  return s.str();
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08" PRIx32, v);
  return buf;
}

size_t colorIndex(const Output& o, int x, int y) {
  return o.target.color_offset + size_t(y) * o.row_stride + size_t(x) * 4;
}

std::string pixelString(const Output& o, int x, int y) {
  const uint8_t* p = &o.color[colorIndex(o, x, y)];
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%u, %u, %u, %u)", p[0], p[1], p[2], p[3]);
  return buf;
}

float depthAt(const Output& o, int x, int y) {
  float f;
  std::memcpy(&f, &o.depth[size_t(y) * o.depth_stride + size_t(x) * 4], 4);
  return f;
}

std::string depthString(const Output& o, int x, int y) {
  const float f = depthAt(o, x, y);
  uint32_t u;
  std::memcpy(&u, &f, 4);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g (%s)", double(f), hex32(u).c_str());
  return buf;
}

// Equal frames, or a message naming the first differing pixel (x, y) and both values.
::testing::AssertionResult sameFrame(const Output& ref, const Output& fast) {
  if (!ref.status.ok()) return ::testing::AssertionFailure() << "reference failed: " << ref.status.error;
  if (!fast.status.ok()) return ::testing::AssertionFailure() << "fast path failed: " << fast.status.error;
  const Target& t = ref.target;
  std::ostringstream msg;
  bool ok = true;
  // Colour, pixel by pixel.
  size_t color_diffs = 0;
  int cx = -1, cy = -1;
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const size_t i = colorIndex(ref, x, y);
      if (std::memcmp(&ref.color[i], &fast.color[i], 4) == 0) continue;
      if (color_diffs++ == 0) cx = x, cy = y;
    }
  if (color_diffs) {
    ok = false;
    msg << "colour: " << color_diffs << " of " << t.width * t.height << " pixels differ; first at (x "
        << cx << ", y " << cy << "): reference " << pixelString(ref, cx, cy) << " fast "
        << pixelString(fast, cx, cy) << " [bytes in memory order]; depth there: reference "
        << depthString(ref, cx, cy) << " fast " << depthString(fast, cx, cy) << "\n";
  }
  // Depth, bit for bit.
  size_t depth_diffs = 0;
  int dx = -1, dy = -1;
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const size_t i = size_t(y) * ref.depth_stride + size_t(x) * 4;
      if (std::memcmp(&ref.depth[i], &fast.depth[i], 4) == 0) continue;
      if (depth_diffs++ == 0) dx = x, dy = y;
    }
  if (depth_diffs) {
    ok = false;
    msg << "depth: " << depth_diffs << " pixels differ; first at (x " << dx << ", y " << dy
        << "): reference " << depthString(ref, dx, dy) << " fast " << depthString(fast, dx, dy)
        << "; colour there: reference " << pixelString(ref, dx, dy) << " fast "
        << pixelString(fast, dx, dy) << "\n";
  }
  // Bytes outside the pixels: row padding of both buffers must be left as it was.
  for (const Output* o : {&ref, &fast}) {
    const char* who = o == &ref ? "reference" : "fast";
    for (size_t b = 0; b < t.color_offset; ++b)
      if (o->color[b] != kColorSentinel) {
        ok = false;
        msg << who << " wrote before the colour buffer: byte " << b << "\n";
      }
    for (int y = 0; y < t.height && t.color_pad; ++y)
      for (size_t b = size_t(t.width) * 4; b < o->row_stride; ++b)
        if (o->color[t.color_offset + size_t(y) * o->row_stride + b] != kColorSentinel) {
          ok = false;
          msg << who << " wrote colour row padding: row " << y << " byte " << b << "\n";
          y = t.height;
          break;
        }
    for (int y = 0; y < t.height; ++y)
      for (size_t b = size_t(t.width) * 4; b < o->depth_stride; ++b)
        if (o->depth[size_t(y) * o->depth_stride + b] != kDepthSentinel) {
          ok = false;
          msg << who << " wrote depth row padding: row " << y << " byte " << b << "\n";
          y = t.height;
          break;
        }
  }
  // Coverage counts.
  if (t.coverage) {
    for (size_t i = 0; i < ref.coverage.size(); ++i)
      if (ref.coverage[i] != fast.coverage[i]) {
        size_t n = 0;
        for (size_t j = i; j < ref.coverage.size(); ++j) n += ref.coverage[j] != fast.coverage[j];
        ok = false;
        msg << "coverage_count: " << n << " entries differ; first at (x " << i % size_t(t.width)
            << ", y " << i / size_t(t.width) << "): reference " << ref.coverage[i] << " fast "
            << fast.coverage[i] << "\n";
        break;
      }
  }
  // The pipeline counters are shared by both paths and must agree too.
  const RenderStats &a = ref.stats, &b = fast.stats;
  auto stat = [&](const char* name, uint64_t x, uint64_t y) {
    if (x == y) return;
    ok = false;
    msg << "stats." << name << ": reference " << x << " fast " << y << "\n";
  };
  stat("triangles_in", a.triangles_in, b.triangles_in);
  stat("triangles_culled", a.triangles_culled, b.triangles_culled);
  stat("triangles_clipped", a.triangles_clipped, b.triangles_clipped);
  stat("triangles_drawn", a.triangles_drawn, b.triangles_drawn);
  stat("pixels_shaded", a.pixels_shaded, b.pixels_shaded);
  if (a.path != RenderPath::kReference || b.path != RenderPath::kFast) {
    ok = false;
    msg << "stats.path: reference " << int(a.path) << " fast " << int(b.path) << "\n";
  }
  if (ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << msg.str();
}

// Collects the comparisons of one test; reports the first few mismatches in full and counts
// the rest, so that a systematic bug does not bury the log.
class Checker {
 public:
  ~Checker() {
    if (failures_ > kReported)
      ADD_FAILURE() << "... and " << failures_ - kReported << " more mismatching frames (" << failures_
                    << " of " << checks_ << ")";
  }
  // Renders `o` with the fast path and compares it with `ref`.
  void check(const Output& ref, const Scene& scene, const Camera& cam, RenderOptions o,
             const std::string& what) {
    o.path = RenderPath::kFast;
    const Output fast = renderFrame(scene, cam, o, ref.target);
    ++checks_;
    ::testing::AssertionResult r = sameFrame(ref, fast);
    if (r && fast.stats.isa != o.isa) {
      r = ::testing::AssertionFailure() << "asked for isa " << isaName(o.isa) << ", ran "
                                        << isaName(fast.stats.isa);
    }
    if (r) return;
    if (failures_++ < kReported)
      ADD_FAILURE() << what << "\n  " << describe(o, ref.target) << "\n  " << r.message();
  }
  int checks() const { return checks_; }

 private:
  static constexpr int kReported = 8;
  int checks_ = 0;
  int failures_ = 0;
};

Output renderReference(const Scene& scene, const Camera& cam, RenderOptions o, const Target& t) {
  o.path = RenderPath::kReference;
  return renderFrame(scene, cam, o, t);
}

std::string sanitize(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

const Shading kShadings[] = {Shading::kFlat, Shading::kGouraud, Shading::kPhong};
const FilterOverride kFilters[] = {FilterOverride::kFile, FilterOverride::kNearest,
                                   FilterOverride::kBilinear, FilterOverride::kTrilinear};
const int kTiles[] = {8, 64, 256};

// ---------------------------------------------------------------------------------------------
// Procedural scenes

struct Procedural {
  const char* name;
  int kind;  // 0 demo, 1 sphere, 2 grid
  int n;
};
void PrintTo(const Procedural& p, std::ostream* os) { *os << p.name; }

const Procedural kProcedural[] = {
    {"demo", 0, 0}, {"sphere16", 1, 16}, {"sphere64", 1, 64}, {"grid8", 2, 8}, {"grid100", 2, 100}};

struct SceneAndCamera {
  Scene scene;
  Camera camera;
};

SceneAndCamera makeProcedural(const Procedural& p, bool srgb) {
  SceneAndCamera r;
  if (p.kind == 0) {
    r.scene = makeDemoScene(&r.camera);
    return r;
  }
  r.scene = p.kind == 1 ? makePeerSphere(p.n, srgb) : makePeerGrid(p.n, srgb);
  r.camera = frameScene(r.scene);
  Light eye;  // the peer's light: white, at the eye, no attenuation
  eye.position = r.camera.eye;
  r.scene.lights.push_back(eye);
  return r;
}

const Target kProceduralTargets[] = {{160, 90}, {97, 61}, {320, 180}, {129, 67}};

class ProceduralFrames : public ::testing::TestWithParam<Procedural> {};

TEST_P(ProceduralFrames, FastEqualsReference) {
  const Procedural& p = GetParam();
  int sp = 0;
  while (std::strcmp(kProcedural[sp].name, p.name) != 0) ++sp;
  const std::vector<Isa> isas = availableIsas();
  const SceneAndCamera scenes[2] = {makeProcedural(p, false), makeProcedural(p, true)};
  Checker checker;
  auto run = [&](RenderOptions o, const Target& t, const std::vector<std::pair<Isa, int>>& fast) {
    const SceneAndCamera& s = scenes[o.srgb ? 1 : 0];
    const Output ref = renderReference(s.scene, s.camera, o, t);
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    for (const auto& [isa, tile] : fast) {
      o.isa = isa;
      o.tile_size = tile;
      checker.check(ref, s.scene, s.camera, o, std::string("scene ") + p.name);
    }
  };
  if (!kLong) {
    // Every shading x filter pair; sRGB, forced samplers, size and (per isa) tile rotate so
    // that each isa meets each value of each axis.
    for (int k = 0; k < 12; ++k) {
      RenderOptions o;
      o.shading = kShadings[k % 3];
      o.filter = kFilters[k / 3];
      o.srgb = (k + sp) % 2 == 0;
      o.force_repeat_trilinear = (k / 2 + sp) % 2 == 0;
      o.cull = k == 10 ? CullMode::kNone : CullMode::kAuto;
      Target t = kProceduralTargets[(k + sp) % 4];
      if (k == 5) t.format = PixelFormat::kBGRA8;
      if (k == 7) t.color_pad = 52, t.depth_pad = 20;
      t.coverage = k == 4;
      std::vector<std::pair<Isa, int>> fast;
      for (size_t i = 0; i < isas.size(); ++i) fast.push_back({isas[i], kTiles[(k + i + sp) % 3]});
      run(o, t, fast);
    }
  } else {
    std::vector<std::pair<Isa, int>> fast;
    for (Isa isa : isas)
      for (int tile : kTiles) fast.push_back({isa, tile});
    for (Shading shading : kShadings)
      for (FilterOverride filter : kFilters)
        for (int srgb = 0; srgb < 2; ++srgb)
          for (int forced = 0; forced < 2; ++forced)
            for (int ti = 0; ti < 3; ++ti) {
              RenderOptions o;
              o.shading = shading;
              o.filter = filter;
              o.srgb = srgb;
              o.force_repeat_trilinear = forced;
              Target t = kProceduralTargets[ti];
              if (ti == 1 && forced) t.format = PixelFormat::kBGRA8;
              if (ti == 1 && !forced) t.color_pad = 12, t.depth_pad = 8;
              run(o, t, fast);
            }
  }
  EXPECT_GT(checker.checks(), 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ProceduralFrames, ::testing::ValuesIn(kProcedural),
                         [](const ::testing::TestParamInfo<Procedural>& i) { return std::string(i.param.name); });

// Full-size frames: many tiles, odd sizes (partial tiles on the right and bottom edges). They
// are written by streaming stores (store.h): rows starting anywhere in a line (1921 wide), on
// line boundaries (1920), and at an odd byte (never streamed), BGRA8 and padded.
TEST(LargeFrames, FastEqualsReference) {
  const std::vector<Isa> isas = availableIsas();
  Checker checker;
  Target odd{1920, 1080, PixelFormat::kBGRA8};
  odd.color_pad = 12, odd.depth_pad = 8, odd.color_offset = 1;
  const Target bgra{1920, 1080, PixelFormat::kBGRA8};
  const struct {
    const Procedural* scene;
    Shading shading;
    Target target;
  } cases[] = {{&kProcedural[0], Shading::kPhong, {1921, 1081}},
               {&kProcedural[4], Shading::kGouraud, bgra},
               {&kProcedural[1], Shading::kPhong, odd}};
  for (const auto& c : cases) {
    const SceneAndCamera s = makeProcedural(*c.scene, true);
    RenderOptions o;
    o.shading = c.shading;
    const Output ref = renderReference(s.scene, s.camera, o, c.target);
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    for (size_t i = 0; i < isas.size(); ++i) {
      o.isa = isas[i];
      o.tile_size = kLong ? kTiles[i % 3] : (i % 2 ? 64 : 128);
      checker.check(ref, s.scene, s.camera, o, std::string("large frame, scene ") + c.scene->name);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// glTF models from the shared assets

std::string assetsDir() { return std::string(TESSERA_SHARED_DIR) + "/assets"; }

// One file per model folder: glTF-Binary (.glb) first, then glTF, glTF-Embedded, any other
// variant; glTF-Draco never (it needs an extension tessera does not implement).
std::vector<std::string> gltfModels() {
  namespace fs = std::filesystem;
  std::vector<std::string> models;
  std::error_code ec;
  if (!fs::is_directory(assetsDir(), ec)) return models;
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(assetsDir(), ec))
    if (e.is_directory()) folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  for (const fs::path& folder : folders) {
    std::vector<fs::path> variants;
    for (const auto& v : fs::directory_iterator(folder, ec))
      if (v.is_directory() && v.path().filename() != "glTF-Draco") variants.push_back(v.path());
    auto rank = [](const fs::path& v) {
      const std::string n = v.filename().string();
      return n == "glTF-Binary" ? 0 : n == "glTF" ? 1 : n == "glTF-Embedded" ? 2 : 3;
    };
    std::sort(variants.begin(), variants.end(), [&](const fs::path& a, const fs::path& b) {
      return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
    });
    for (const fs::path& v : variants) {
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(v, ec)) {
        const std::string ext = f.path().extension().string();
        if (ext == ".glb" || ext == ".gltf") files.push_back(f.path());
      }
      std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
        return a.extension() != b.extension() ? a.extension() == ".glb" : a < b;
      });
      if (!files.empty()) {
        models.push_back(fs::relative(files.front(), assetsDir()).string());
        break;
      }
    }
  }
  return models;
}

std::vector<std::string> gltfParams() {
  std::vector<std::string> m = gltfModels();
  if (m.empty()) m.push_back("");  // one test that skips, saying why
  return m;
}

class GltfFrames : public ::testing::TestWithParam<std::string> {};

TEST_P(GltfFrames, FastEqualsReference) {
  if (GetParam().empty()) GTEST_SKIP() << "no glTF models under " << assetsDir() << " (shared assets absent)";
  const std::string path = assetsDir() + "/" + GetParam();
  Scene scene;
  GltfLoadOptions lo;
  const Status loaded = loadGltf(path, lo, &scene);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  // The frames with cull none take the materials' roughness as shininess maps (file
  // samplers) or are carved out of the built-in wood volume (forced samplers).
  Scene rough, solid = scene;
  lo.shininess_from_roughness = true;
  ASSERT_TRUE(loadGltf(path, lo, &rough).ok());
  solid.textures.push_back(makeSolidTexture(SolidPattern::kWood, 16));
  applySolidTexture(solid, int(solid.textures.size()) - 1);
  const Camera cam = frameScene(scene);
  Light eye;
  eye.position = cam.eye;
  for (Scene* s : {&scene, &rough, &solid}) s->lights.assign(1, eye);
  const std::vector<Isa> isas = availableIsas();
  Checker checker;
  // k: shading k / 4, forced samplers k % 2, cull (k / 2) % 2. The default run gives isa i the
  // combinations with (k + i) % 3 == 0: each isa meets every shading, sampler and cull value.
  for (int k = 0; k < 12; ++k) {
    RenderOptions o;
    o.shading = kShadings[k / 4];
    o.force_repeat_trilinear = k % 2 == 1;
    o.cull = (k / 2) % 2 ? CullMode::kNone : CullMode::kAuto;
    o.srgb = k % 5 != 4;
    Target t{480, 270};
    if (k == 0) t.format = PixelFormat::kBGRA8;
    if (k == 1) t.color_pad = 36, t.depth_pad = 28;
    t.coverage = k == 6;
    std::vector<Isa> run;
    for (size_t i = 0; i < isas.size(); ++i)
      if (kLong || (k + i) % 3 == 0) run.push_back(isas[i]);
    if (run.empty()) continue;
    const Scene& s = o.cull != CullMode::kNone ? scene : o.force_repeat_trilinear ? solid : rough;
    const Output ref = renderReference(s, cam, o, t);
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    for (size_t j = 0; j < run.size(); ++j) {
      o.isa = run[j];
      o.tile_size = kLong ? kTiles[(k + j) % 3] : 64;
      checker.check(ref, s, cam, o,
                    "model " + GetParam() +
                        (&s == &rough ? " (shininess from roughness)" : &s == &solid ? " (wood volume)" : ""));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Assets, GltfFrames, ::testing::ValuesIn(gltfParams()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           if (i.param.empty()) return std::string("NoAssets");
                           return sanitize(i.param.substr(0, i.param.find('/')));
                         });

// ---------------------------------------------------------------------------------------------
// Random scenes

// Portable draws from mt19937 (bit-identical on every standard library).
class Rng {
 public:
  explicit Rng(uint32_t seed) : g_(seed) {}
  uint32_t bits() { return g_(); }
  float unit() { return float(g_() >> 8) * (1.0f / 16777216.0f); }  // [0, 1)
  float range(float lo, float hi) { return lo + (hi - lo) * unit(); }
  int below(int n) { return int(g_() % uint32_t(n)); }
  bool chance(float p) { return unit() < p; }
  glm::vec3 vec3(float lo, float hi) { return {range(lo, hi), range(lo, hi), range(lo, hi)}; }
  glm::vec3 direction() {
    for (;;) {
      const glm::vec3 v = vec3(-1.0f, 1.0f);
      const float l = glm::length(v);
      if (l > 0.1f && l <= 1.0f) return v / l;
    }
  }

 private:
  std::mt19937 g_;
};

Texture randomTexture(Rng& rng, int index) {
  static const int kSizes[] = {1, 2, 3, 4, 5, 7, 8, 13, 16, 17, 32};
  const int w = kSizes[rng.below(11)], h = kSizes[rng.below(11)];
  const int alpha_kind = rng.below(3);  // opaque, random, binary
  std::vector<uint8_t> px(size_t(w) * h * 4);
  for (size_t i = 0; i < px.size(); i += 4) {
    px[i] = uint8_t(rng.bits());
    px[i + 1] = uint8_t(rng.bits());
    px[i + 2] = uint8_t(rng.bits());
    px[i + 3] = alpha_kind == 0 ? 255 : alpha_kind == 1 ? uint8_t(rng.bits()) : (rng.chance(0.5f) ? 255 : 0);
  }
  Texture t;
  const bool srgb = rng.chance(0.6f);
  const bool linear_mips = rng.chance(0.5f);
  EXPECT_TRUE(makeTexture(px.data(), w, h, srgb, linear_mips, "random" + std::to_string(index), &t).ok());
  return t;
}

// A volume of random texels, small and odd sizes.
Texture randomVolume(Rng& rng) {
  static const int kSizes[] = {1, 2, 3, 5, 8, 9};
  const int w = kSizes[rng.below(6)], h = kSizes[rng.below(6)], d = 2 + rng.below(6);
  std::vector<uint8_t> px(size_t(w) * h * d * 4);
  for (uint8_t& b : px) b = uint8_t(rng.bits());
  Texture t;
  EXPECT_TRUE(makeVolumeTexture(px.data(), w, h, d, rng.chance(0.6f), "volume", &t).ok());
  return t;
}

// One of texture_count (> 0) textures, either uv set, any sampler.
TextureRef randomTextureRef(Rng& rng, int texture_count) {
  static const Wrap kWraps[] = {Wrap::kRepeat, Wrap::kClampToEdge, Wrap::kMirroredRepeat};
  static const MipFilter kMips[] = {MipFilter::kNone, MipFilter::kNearest, MipFilter::kLinear};
  TextureRef r;
  r.texture = rng.below(texture_count);
  r.texcoord = rng.chance(0.3f) ? 1 : 0;
  r.sampler.wrap_s = kWraps[rng.below(3)];
  r.sampler.wrap_t = kWraps[rng.below(3)];
  r.sampler.mag_linear = rng.chance(0.5f);
  r.sampler.min_linear = rng.chance(0.5f);
  r.sampler.mip = kMips[rng.below(3)];
  return r;
}

// texture_count 2D textures, then the volume `volume` (-1: none).
Material randomMaterial(Rng& rng, int texture_count, int volume) {
  Material m;
  const glm::vec3 rgb = rng.vec3(0.0f, 1.2f);
  m.base_color = glm::vec4(rgb, rng.chance(0.5f) ? 1.0f : rng.unit());
  if (texture_count > 0 && rng.chance(0.75f)) {
    m.base_color_texture = randomTextureRef(rng, texture_count);
  }
  m.double_sided = rng.chance(0.5f);
  const int a = rng.below(4);
  m.alpha_mode = a < 2 ? AlphaMode::kOpaque : a == 2 ? AlphaMode::kMask : AlphaMode::kBlend;
  m.alpha_cutoff = rng.unit();
  if (texture_count > 0 && rng.chance(0.4f)) {  // a normal map (any texture's texels will do)
    m.normal_texture = randomTextureRef(rng, texture_count);
    m.normal_scale = rng.chance(0.2f) ? 1.0f : rng.range(-2.0f, 2.0f);
  }
  if (texture_count > 0 && rng.chance(0.35f)) {  // a shininess map: any channel, bias and scale
    m.shininess_texture = randomTextureRef(rng, texture_count);
    m.shininess_channel = rng.below(4);
    const bool plain = rng.chance(0.3f);  // texels 255 give the frame's (often whole) exponent
    m.shininess_bias = plain ? 0.0f : rng.range(-0.5f, 1.5f);
    m.shininess_scale = plain ? 1.0f : rng.range(-2.0f, 2.0f);
  }
  if (m.base_color_texture.texture >= 0 && rng.chance(0.25f)) {  // projected, q of any sign
    m.base_color_texture.projected = true;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m.base_color_texture.projector[c][r] = rng.range(-2.0f, 2.0f);
  }
  if (volume >= 0 && rng.chance(0.4f)) {  // a solid texture: (s, t, r) from a random matrix
    static const Wrap kWraps[] = {Wrap::kRepeat, Wrap::kClampToEdge, Wrap::kMirroredRepeat};
    m.base_color_texture = randomTextureRef(rng, 1);
    m.base_color_texture.texture = volume;
    m.base_color_texture.sampler.wrap_r = kWraps[rng.below(3)];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m.base_color_texture.projector[c][r] = rng.range(-2.0f, 2.0f);
  }
  return m;
}

float oddValue(Rng& rng) {
  const float v[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                     -std::numeric_limits<float>::infinity(), 1e30f, -1e30f, 0.0f};
  return v[rng.below(6)];
}

// A primitive of triangles of every kind. `eye` (world space) is where the instance-0 copy
// places the triangles meant to cross the near plane or lie behind the camera.
Primitive randomPrimitive(Rng& rng, int material_count, const glm::vec3& eye, bool odd_values) {
  Primitive p;
  const bool normals = rng.chance(0.85f), colors = rng.chance(0.4f), uv0 = rng.chance(0.85f),
             uv1 = rng.chance(0.4f), tangents = rng.chance(0.6f);
  const float uv_scale = rng.chance(0.1f) ? 1e4f : rng.range(0.5f, 4.0f);
  auto vertex = [&](const glm::vec3& pos) {
    p.positions.push_back(pos);
    if (normals) p.normals.push_back(rng.chance(0.05f) ? glm::vec3(0.0f) : rng.vec3(-1.0f, 1.0f));
    if (colors) p.colors.push_back(glm::vec4{rng.vec3(-0.2f, 1.3f), rng.range(-0.1f, 1.1f)});
    if (uv0) p.uv0.push_back(glm::vec2{rng.range(-uv_scale, uv_scale), rng.range(-uv_scale, uv_scale)});
    if (uv1) p.uv1.push_back(glm::vec2{rng.range(-2.0f, 3.0f), rng.range(-2.0f, 3.0f)});
    if (tangents)  // handedness mostly +-1, sometimes in between (interpolated across a seam)
      p.tangents.push_back(glm::vec4{rng.chance(0.05f) ? glm::vec3(0.0f) : rng.vec3(-1.0f, 1.0f),
                                     rng.chance(0.8f) ? (rng.chance(0.5f) ? 1.0f : -1.0f) : rng.range(-1.0f, 1.0f)});
    if (odd_values && rng.chance(0.02f)) {  // NaN / Inf in one attribute
      const int which = rng.below(5);
      if (which == 4 && tangents) p.tangents.back().x = oddValue(rng);
      if (which == 0 && normals) p.normals.back().y = oddValue(rng);
      if (which == 1 && colors) p.colors.back().x = oddValue(rng);
      if (which == 2 && uv0) p.uv0.back().x = oddValue(rng);
      if (which == 3) p.positions.back().z = oddValue(rng);
    }
    return uint32_t(p.positions.size() - 1);
  };
  const int triangles = rng.chance(0.03f) ? 2000 + rng.below(5000) : 1 + rng.below(24);  // many: batches
  for (int i = 0; i < triangles; ++i) {
    const int kind = rng.below(100);
    glm::vec3 v[3];
    if (kind < 45) {  // ordinary
      for (auto& q : v) q = rng.vec3(-1.5f, 1.5f);
    } else if (kind < 55) {  // tiny: sub-pixel
      const glm::vec3 c = rng.vec3(-1.0f, 1.0f);
      const float r = rng.range(1e-5f, 2e-2f);
      for (auto& q : v) q = c + rng.vec3(-r, r);
    } else if (kind < 63) {  // huge: far beyond the guard band, up to +-1e7
      for (auto& q : v) {
        const glm::vec3 dir = rng.vec3(-1.0f, 1.0f);
        q = dir * std::pow(10.0f, rng.range(1.0f, 7.0f));
      }
      if (rng.chance(0.5f)) v[0] = rng.vec3(-1.0f, 1.0f);
    } else if (kind < 73) {  // around the eye: crossing the near plane, or behind the camera
      for (auto& q : v) q = eye + rng.vec3(-1.5f, 1.5f);
    } else if (kind < 80) {  // degenerate
      v[0] = rng.vec3(-1.0f, 1.0f);
      v[1] = rng.chance(0.5f) ? v[0] : rng.vec3(-1.0f, 1.0f);
      v[2] = v[0] + (v[1] - v[0]) * rng.range(-1.0f, 2.0f);
    } else if (kind < 90 && !p.indices.empty()) {  // overlapping: an earlier triangle again
      const size_t t = size_t(rng.below(int(p.indices.size() / 3))) * 3;
      const int rot = rng.below(3);
      for (int j = 0; j < 3; ++j) v[j] = p.positions[p.indices[t + (j + rot) % 3]];
      if (rng.chance(0.3f)) {  // or a slightly shifted copy
        const glm::vec3 d = rng.vec3(-0.01f, 0.01f);
        for (auto& q : v) q += d;
      }
    } else if (kind < 95 && !p.indices.empty()) {  // sharing an edge with the previous one
      const size_t t = p.indices.size() - 3;
      const uint32_t a = p.indices[t + 1], b = p.indices[t];
      p.indices.insert(p.indices.end(), {a, b, vertex(rng.vec3(-1.5f, 1.5f))});
      continue;
    } else {  // large but within the guard band: covers the whole frame
      for (auto& q : v) q = rng.vec3(-40.0f, 40.0f);
    }
    const uint32_t a = vertex(v[0]), b = vertex(v[1]), c = vertex(v[2]);
    p.indices.insert(p.indices.end(), {a, b, c});
  }
  p.material = rng.below(material_count + 1) - 1;  // -1: the default material
  return p;
}

glm::mat4 randomTransform(Rng& rng) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), rng.vec3(-1.0f, 1.0f));
  const float angle = rng.range(0.0f, 6.2831853f);
  m = glm::rotate(m, angle, rng.direction());
  glm::vec3 s(rng.range(0.5f, 1.5f));
  if (rng.chance(0.3f)) s = rng.vec3(0.3f, 1.7f);
  if (rng.chance(0.25f)) s.x = -s.x;  // mirrored: front faces become clockwise
  return glm::scale(m, s);
}

struct RandomCase {
  Scene scene;
  Camera camera;
  RenderOptions options;
  Target target;
};

RandomCase makeRandomCase(uint32_t seed) {
  Rng rng(seed * 2654435761u + 12345u);
  RandomCase rc;
  Scene& s = rc.scene;
  // Camera first: some triangles are placed around its eye.
  Camera& cam = rc.camera;
  cam.eye = rng.direction();
  cam.eye *= rng.range(1.5f, 6.0f);
  cam.target = rng.vec3(-0.5f, 0.5f);
  cam.up = rng.chance(0.8f) ? glm::vec3(0, 1, 0) : rng.direction();
  if (!(glm::length(glm::cross(cam.target - cam.eye, cam.up)) > 1e-3f)) cam.up = glm::vec3(1, 0, 0);
  cam.fovy_degrees = rng.range(20.0f, 110.0f);
  cam.znear = rng.range(0.01f, 0.5f);
  cam.zfar = cam.znear * rng.range(10.0f, 1000.0f);
  if (rng.chance(0.15f)) {
    cam.use_matrices = true;
    cam.view = glm::lookAt(cam.eye, cam.target, cam.up);
    const float aspect = rng.range(0.5f, 2.0f);
    const int kind = rng.below(10);
    if (kind == 0) {  // any matrix: w of either sign, z outside the depth range
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) cam.projection[c][r] = rng.range(-2.0f, 2.0f);
    } else if (kind < 5) {
      const float e = rng.range(0.5f, 4.0f);
      cam.projection = glm::ortho(-e * aspect, e * aspect, -e, e, cam.znear, cam.zfar);
    } else {
      cam.projection = glm::perspective(glm::radians(cam.fovy_degrees), aspect, cam.znear, cam.zfar);
    }
  }
  const int textures = rng.below(4);
  for (int i = 0; i < textures; ++i) s.textures.push_back(randomTexture(rng, i));
  const int volume = rng.chance(0.3f) ? textures : -1;  // after the 2D ones: maps never read it
  if (volume >= 0) s.textures.push_back(randomVolume(rng));
  const int materials = 1 + rng.below(4);
  for (int i = 0; i < materials; ++i) s.materials.push_back(randomMaterial(rng, textures, volume));
  const bool odd_values = rng.chance(0.1f);
  const int meshes = 1 + rng.below(2);
  for (int m = 0; m < meshes; ++m) {
    Mesh mesh;
    const int prims = 1 + rng.below(3);
    for (int i = 0; i < prims; ++i) mesh.primitives.push_back(randomPrimitive(rng, materials, cam.eye, odd_values));
    s.meshes.push_back(std::move(mesh));
  }
  const int instances = 1 + rng.below(3);
  for (int i = 0; i < instances; ++i) {
    // Instance i < meshes draws mesh i untransformed (so the triangles placed around the eye
    // are there); the others re-use a mesh under a random transform, possibly mirrored.
    Instance inst;
    inst.mesh = i < meshes ? i : rng.below(meshes);
    inst.world = i < meshes ? glm::mat4(1.0f) : randomTransform(rng);
    s.instances.push_back(inst);
  }
  const int lights = rng.below(4);
  for (int i = 0; i < lights; ++i) {
    Light l;
    if (rng.chance(0.35f)) {
      l.type = LightType::kDirectional;
      l.direction = rng.direction();
      l.direction *= rng.range(0.5f, 3.0f);
    } else {
      l.position = rng.vec3(-5.0f, 5.0f);
      l.attenuation = rng.chance(0.15f) ? glm::vec3(0.0f)
                                        : glm::vec3{rng.range(0.0f, 2.0f), rng.range(0.0f, 0.5f), rng.range(0.0f, 0.3f)};
      if (rng.chance(0.05f)) l.attenuation = rng.vec3(-1.0f, 1.0f);  // negative: f_att < 0
    }
    l.color = rng.vec3(0.0f, 1.5f);
    s.lights.push_back(l);
  }
  s.ambient = rng.vec3(0.0f, 1.0f);

  RenderOptions& o = rc.options;
  o.shading = kShadings[rng.below(3)];
  static const CullMode kCulls[] = {CullMode::kAuto, CullMode::kBack, CullMode::kNone};
  o.cull = kCulls[rng.below(3)];
  o.filter = kFilters[rng.below(4)];
  o.force_repeat_trilinear = rng.chance(0.3f);
  o.srgb = rng.chance(0.5f);
  o.phong.ka = rng.range(0.0f, 0.5f);
  o.phong.kd = rng.range(0.0f, 1.2f);
  o.phong.ks = rng.range(0.0f, 1.0f);
  static const float kShininess[] = {0.01f, 0.5f, 1.0f, 32.0f, 512.0f, 4096.0f};
  o.phong.shininess = rng.chance(0.5f) ? kShininess[rng.below(6)] : rng.range(0.5f, 512.0f);
  static const int kAllTiles[] = {8, 16, 32, 64, 128, 256};
  o.tile_size = kAllTiles[rng.below(6)];

  Target& t = rc.target;
  if (rng.chance(0.35f)) {
    t.width = 1 + rng.below(96);
    t.height = 1 + rng.below(72);
  }
  if (rng.chance(0.2f)) t.format = PixelFormat::kBGRA8;
  if (rng.chance(0.2f)) t.color_pad = size_t(1 + rng.below(40)), t.depth_pad = size_t(4 * (1 + rng.below(8)));
  t.coverage = rng.chance(0.3f);
  if (rng.chance(0.2f)) t.color_offset = size_t(1 + rng.below(3));
  t.depth = !rng.chance(0.1f);
  return rc;
}

int randomSeedCount() { return kLong ? 2500 : 500; }

class RandomScenes : public ::testing::TestWithParam<Isa> {};

TEST_P(RandomScenes, FastEqualsReference) {
  const Isa isa = GetParam();
  uint32_t first = 1, last = uint32_t(randomSeedCount());
  if (const char* one = std::getenv("TESSERA_RANDOM_SEED")) first = last = uint32_t(std::strtoul(one, nullptr, 10));
  Checker checker;
  static const int kAllTiles[] = {8, 16, 32, 64, 128, 256};
  for (uint32_t seed = first; seed <= last; ++seed) {
    const RandomCase rc = makeRandomCase(seed);
    const Output ref = renderReference(rc.scene, rc.camera, rc.options, rc.target);
    ASSERT_TRUE(ref.status.ok()) << "seed " << seed << ": " << ref.status.error;
    RenderOptions o = rc.options;
    o.isa = isa;
    checker.check(ref, rc.scene, rc.camera, o, "random scene, seed " + std::to_string(seed));
    if (kLong) {  // and every other tile size
      for (int tile : kAllTiles) {
        if (tile == rc.options.tile_size) continue;
        o.tile_size = tile;
        checker.check(ref, rc.scene, rc.camera, o, "random scene, seed " + std::to_string(seed));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isas, RandomScenes, ::testing::ValuesIn(availableIsas()),
                         [](const ::testing::TestParamInfo<Isa>& i) { return std::string(isaName(i.param)); });

// The generator is deterministic: a reported seed reproduces its scene.
TEST(RandomSceneGenerator, IsDeterministic) {
  const RandomCase a = makeRandomCase(7), b = makeRandomCase(7);
  ASSERT_EQ(a.scene.meshes.size(), b.scene.meshes.size());
  const Primitive &pa = a.scene.meshes[0].primitives[0], &pb = b.scene.meshes[0].primitives[0];
  ASSERT_EQ(pa.positions.size(), pb.positions.size());
  EXPECT_EQ(std::memcmp(pa.positions.data(), pb.positions.data(), pa.positions.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(a.options.tile_size, b.options.tile_size);
}

// ---------------------------------------------------------------------------------------------
// Coverage counts

TEST(Coverage, CountsMatchReference) {
  Checker checker;
  const std::vector<Isa> isas = availableIsas();
  int nonzero_frames = 0;
  auto run = [&](const Scene& scene, const Camera& cam, RenderOptions o, Target t, const std::string& what) {
    t.coverage = true;
    const Output ref = renderReference(scene, cam, o, t);
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    uint64_t total = 0;
    for (uint32_t c : ref.coverage) total += c;
    nonzero_frames += total > 0;
    for (size_t i = 0; i < isas.size(); ++i) {
      o.isa = isas[i];
      o.tile_size = kTiles[i % 3];
      checker.check(ref, scene, cam, o, what);
    }
  };
  for (const Procedural& p : {kProcedural[0], kProcedural[1], kProcedural[3]}) {
    const SceneAndCamera s = makeProcedural(p, true);
    for (CullMode cull : {CullMode::kAuto, CullMode::kNone}) {
      RenderOptions o;
      o.cull = cull;
      run(s.scene, s.camera, o, Target{97, 61}, std::string("coverage, scene ") + p.name);
    }
  }
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const RandomCase rc = makeRandomCase(seed);
    RenderOptions o = rc.options;
    o.cull = CullMode::kNone;
    run(rc.scene, rc.camera, o, rc.target, "coverage, random seed " + std::to_string(seed));
  }
  EXPECT_GE(nonzero_frames, 6) << "the coverage scenes cover too little to be a test";
}


// ---------------------------------------------------------------------------------------------
// The parallel front end: chunks of triangles culled and sorted to screen regions in
// parallel, regions set up and drawn in parallel, and draws grouped for the vertex stage.
// Its edge cases are exercised on purpose here.

// Triangles that all cross the near plane: each clips to a quad, i.e. two setups, so the
// cull clips each once for its regions, and each region sets it up again.
// A scene of the one primitive p, drawn once, lit by a point light at `light`.
Scene primitiveScene(Primitive p, glm::vec3 light) {
  Scene s;
  Mesh mesh;
  mesh.primitives.push_back(std::move(p));
  s.meshes.push_back(std::move(mesh));
  Instance inst;
  inst.mesh = 0;
  s.instances.push_back(inst);
  Light l;
  l.position = light;
  s.lights.push_back(l);
  return s;
}

Scene nearPlaneScene(int triangles, uint32_t seed) {
  Rng rng(seed);
  Primitive p;
  for (int i = 0; i < triangles; ++i) {
    const glm::vec3 behind(rng.range(-1.0f, 1.0f), rng.range(-1.0f, 1.0f), rng.range(0.2f, 2.0f));
    for (const glm::vec3& v : {behind, glm::vec3(rng.range(-3.0f, 3.0f), rng.range(-3.0f, 3.0f), rng.range(-6.0f, -1.0f)),
                               glm::vec3(rng.range(-3.0f, 3.0f), rng.range(-3.0f, 3.0f), rng.range(-6.0f, -1.0f))}) {
      p.indices.push_back(uint32_t(p.positions.size()));
      p.positions.push_back(v);
      p.colors.push_back(glm::vec4(rng.vec3(0.0f, 1.0f), 1.0f));
    }
  }
  generateNormals(p, 60.0f);
  return primitiveScene(std::move(p), glm::vec3(0.5f, 1.0f, 0.0f));
}

TEST(FrontEnd, HeavilyClippedChunksEqualReference) {
  const Scene scene = nearPlaneScene(3000, 7);
  Camera cam;
  cam.eye = glm::vec3(0.0f);
  cam.target = glm::vec3(0.0f, 0.0f, -1.0f);
  cam.znear = 0.5f;
  cam.zfar = 10.0f;
  const std::vector<Isa> isas = availableIsas();
  Checker checker;
  for (Shading shading : kShadings) {
    RenderOptions o;
    o.shading = shading;
    o.cull = CullMode::kNone;
    o.tile_size = 32;
    const Output ref = renderReference(scene, cam, o, Target{160, 90});
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    // The premise: every triangle is clipped, ~1.6 setups each; each reserves
    // kMaxSetupsPerTriangle of a region's slots.
    EXPECT_EQ(ref.stats.triangles_clipped, 3000u);
    EXPECT_GT(ref.stats.triangles_drawn, 4200u);
    for (int threads : {1, 2, 3}) {
      o.threads = threads;
      o.isa = isas[size_t(threads) % isas.size()];
      checker.check(ref, scene, cam, o, std::string("near-plane scene, ") + shadingName(shading) +
                                            ", threads " + std::to_string(threads));
      // Redone chunks must not count (or draw) twice.
      o.path = RenderPath::kFast;
      const Output fast = renderFrame(scene, cam, o, Target{160, 90});
      EXPECT_EQ(fast.stats.triangles_in, ref.stats.triangles_in);
      EXPECT_EQ(fast.stats.triangles_drawn, ref.stats.triangles_drawn);
      EXPECT_EQ(fast.stats.pixels_shaded, ref.stats.pixels_shaded);
    }
  }
  EXPECT_EQ(checker.checks(), 9);
}

// Regions (fast_renderer.cpp: 128 pixels, 4096 record slots a worker): one region gets more
// triangles than its slots hold, so it draws its tiles several times within a batch, and
// others straddle region borders, so they are set up in each region they overlap. All lie at
// one depth, overlapping, so any change of order between or within those draws shows (the
// first triangle at a pixel wins the depth test), and counting a triangle once per region
// would show in the stats.
TEST(FrontEnd, RegionsKeepSubmissionOrder) {
  Rng rng(31);
  Primitive p;
  auto triangle = [&](float x, float y, float size) {
    for (int k = 0; k < 3; ++k) {
      p.indices.push_back(uint32_t(p.positions.size()));
      p.positions.push_back(glm::vec3(x + rng.range(-size, size), y + rng.range(-size, size), 0.0f));
      p.colors.push_back(glm::vec4(rng.vec3(0.0f, 1.0f), 1.0f));
    }
  };
  for (int i = 0; i < 14000; ++i) triangle(rng.range(4.0f, 120.0f), rng.range(4.0f, 120.0f), 4.0f);
  for (int i = 0; i < 3000; ++i) {  // across the borders at x = 128 and y = 128 (and 256)
    const bool vertical = rng.chance(0.5f);
    const float along = rng.range(0.0f, vertical ? 180.0f : 320.0f);
    const float across = (rng.chance(0.8f) ? 128.0f : 256.0f) + rng.range(-6.0f, 6.0f);
    triangle(vertical ? across : along, vertical ? along : across, rng.chance(0.1f) ? 60.0f : 6.0f);
  }
  p.normals.assign(p.positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
  const Scene scene = primitiveScene(std::move(p), glm::vec3(160.0f, 90.0f, 100.0f));
  Camera cam;  // world x, y = pixel coordinates, row 0 at the top
  cam.use_matrices = true;
  cam.projection = glm::ortho(0.0f, 320.0f, 180.0f, 0.0f, -1.0f, 1.0f);
  const std::vector<Isa> isas = availableIsas();
  Checker checker;
  for (Shading shading : kShadings) {
    RenderOptions o;
    o.shading = shading;
    o.cull = CullMode::kNone;
    const Output ref = renderReference(scene, cam, o, Target{320, 180});
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    EXPECT_GT(ref.stats.triangles_drawn, 15000u);  // the premise: region (0, 0) alone gets ~14000
    for (int tile : {8, 64, 256})
      for (int threads : {1, 2, 3}) {
        o.tile_size = tile;
        o.threads = threads;
        o.isa = isas[size_t(tile + threads) % isas.size()];
        checker.check(ref, scene, cam, o, std::string("regions, ") + shadingName(shading) + ", tile " +
                                              std::to_string(tile) + ", threads " + std::to_string(threads));
      }
  }
  EXPECT_EQ(checker.checks(), 27);
}

// The deferred resolve shades blocks of pixels (4 x 4 on AVX-512) and takes a lane's texture
// derivatives from the lanes of its 2x2 quad where the whole quad is its triangle's. Micro
// triangles with unrelated uv at every vertex make derivatives taken from another triangle
// pick other mip levels: bands of triangles of 10, 3 and 1.3 pixels give blocks of one
// triangle, of a few (selected) and of many (gathered), the last in the tiles' last rows,
// which are not a whole block (47 rows; tiles of 8 and 64): rows past the tile are loaded
// as copies of the block's first, and must not pass for a lane's quad.
TEST(Resolve, MicroTrianglesTakeTheirOwnTextureDerivatives) {
  Rng rng(43);
  Primitive p;
  auto cellRow = [&](float y0, float cell, int rows) {
    for (int r = 0; r < rows; ++r)
      for (float x = 0.0f; x < 61.0f; x += cell) {
        const float y = y0 + float(r) * cell;
        const glm::vec3 c[4] = {{x, y, 0.0f}, {x + cell, y, 0.0f}, {x, y + cell, 0.0f}, {x + cell, y + cell, 0.0f}};
        for (int k : {0, 1, 2, 1, 3, 2}) {
          p.indices.push_back(uint32_t(p.positions.size()));
          p.positions.push_back(c[k]);
          p.uv0.push_back(glm::vec2(rng.range(-4.0f, 4.0f), rng.range(-4.0f, 4.0f)));
        }
      }
  };
  cellRow(0.0f, 10.0f, 2);
  cellRow(20.0f, 3.0f, 4);
  cellRow(32.0f, 1.3f, 12);  // down to the last row, 46
  p.normals.assign(p.positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
  p.material = 0;
  Scene scene = primitiveScene(std::move(p), glm::vec3(30.0f, 22.0f, 50.0f));
  std::vector<uint8_t> texels(32 * 32 * 4);
  for (uint8_t& b : texels) b = uint8_t(rng.bits());
  Texture texture;
  ASSERT_TRUE(makeTexture(texels.data(), 32, 32, true, true, "noise", &texture).ok());
  scene.textures.push_back(std::move(texture));
  Material m;
  m.base_color_texture.texture = 0;  // trilinear, repeat
  scene.materials.push_back(m);
  Camera cam;  // world x, y = pixel coordinates, row 0 at the top
  cam.use_matrices = true;
  cam.projection = glm::ortho(0.0f, 61.0f, 47.0f, 0.0f, -1.0f, 1.0f);
  const Target target{61, 47};
  Checker checker;
  RenderOptions o;
  o.cull = CullMode::kNone;
  const Output ref = renderReference(scene, cam, o, target);
  ASSERT_TRUE(ref.status.ok()) << ref.status.error;
  // The premise: ~1100 triangles of 0.85 px² in the last band, most pixels of a 4 x 4 block
  // each of its own.
  EXPECT_GT(ref.stats.triangles_drawn, 1000u);
  for (Isa isa : availableIsas())
    for (int tile : {8, 64}) {
      o.isa = isa;
      o.tile_size = tile;
      checker.check(ref, scene, cam, o, std::string("micro triangles, ") + isaName(isa) + ", tile " + std::to_string(tile));
    }
  EXPECT_EQ(checker.checks(), int(2 * availableIsas().size()));
}

// More vertices than the vertex stage transforms ahead (2^18): the draws are split into
// groups, and a draw larger than the budget is transformed alone.
TEST(FrontEnd, DrawGroupsBeyondTheVertexBudgetEqualReference) {
  Scene scene = makePeerSphere(300, false);  // ~90k vertices per instance
  const Camera cam = frameScene(scene);
  Light eye;
  eye.position = cam.eye;
  scene.lights.push_back(eye);
  Primitive big = scene.meshes[0].primitives[0];  // 4x the vertices: over the budget alone
  Primitive& grown = big;
  const size_t n = grown.positions.size();
  for (int copy = 1; copy < 4; ++copy)
    for (size_t i = 0; i < n; ++i) {
      grown.positions.push_back(grown.positions[i] * (1.0f - 0.01f * float(copy)));
      grown.normals.push_back(grown.normals[i]);
      if (!grown.uv0.empty()) grown.uv0.push_back(grown.uv0[i]);
    }
  const size_t base_indices = grown.indices.size();
  for (int copy = 1; copy < 4; ++copy)
    for (size_t i = 0; i < base_indices; ++i) grown.indices.push_back(grown.indices[i] + uint32_t(copy * n));
  Mesh big_mesh;
  big_mesh.primitives.push_back(std::move(big));
  scene.meshes.push_back(std::move(big_mesh));
  // The small sphere normal-mapped (the big one has no tangents): its groups set up from full
  // vertices, the big one's from set-up records.
  ASSERT_TRUE(generateTangents(scene.meshes[0].primitives[0], 0));
  ASSERT_EQ(scene.meshes[0].primitives[0].material, 0);
  scene.materials[0].normal_texture.texture = 0;
  for (int i = 0; i < 4; ++i) {  // 4 small instances (grouped 2 by 2), the big one, 1 small
    Instance inst;
    inst.mesh = i == 3 ? 1 : 0;
    inst.world = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f * float(i) - 0.45f, 0.0f, 0.0f));
    scene.instances.push_back(inst);
  }
  ASSERT_GT(n * 4, size_t(1) << 18);
  RenderOptions o;
  o.isa = availableIsas()[0];
  const Output ref = renderReference(scene, cam, o, Target{160, 90});
  ASSERT_TRUE(ref.status.ok()) << ref.status.error;
  Checker checker;
  for (int threads : {1, 2}) {
    o.threads = threads;
    checker.check(ref, scene, cam, o, "vertex groups, threads " + std::to_string(threads));
  }
}

// A draw of more than 2^20 vertices (fast_renderer.cpp's kWindowVertices) is drawn in windows
// of its vertices: in index order (two windows, the second resuming mid-draw) and with its
// triangles shuffled (every chunk spans the whole mesh: one window of all of it).
TEST(Windows, HugeDrawEqualsReference) {
  Scene scene = makePeerGrid(1030, false);  // 1,062,961 vertices, 2,121,800 triangles
  ASSERT_GT(scene.meshes[0].primitives[0].positions.size(), size_t(1) << 20);
  const Camera cam = frameScene(scene);
  Light eye;
  eye.position = cam.eye;
  scene.lights.push_back(eye);
  RenderOptions o;
  o.isa = availableIsas()[0];
  Checker checker;
  for (const bool shuffled : {false, true}) {
    if (shuffled) {
      std::vector<uint32_t>& idx = scene.meshes[0].primitives[0].indices;
      std::vector<size_t> order(idx.size() / 3);
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::shuffle(order.begin(), order.end(), std::mt19937(7));
      std::vector<uint32_t> out(idx.size());
      for (size_t i = 0; i < order.size(); ++i)
        for (int k = 0; k < 3; ++k) out[3 * i + k] = idx[3 * order[i] + k];
      idx = std::move(out);
    }
    const Output ref = renderReference(scene, cam, o, Target{96, 54});
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    for (int threads : {1, 2}) {
      o.threads = threads;
      checker.check(ref, scene, cam, o, std::string(shuffled ? "shuffled" : "in order") +
                                            ", threads " + std::to_string(threads));
    }
  }
}

// The counts and the stage times of a frame are consistent, and both paths count alike.
TEST(FrontEnd, StatsAreConsistent) {
  const SceneAndCamera s = makeProcedural(kProcedural[4], true);
  for (int threads : {1, 2}) {
    RenderOptions o;
    o.threads = threads;
    const Output fast = renderFrame(s.scene, s.camera, o, Target{320, 180});
    const Output ref = renderReference(s.scene, s.camera, o, Target{320, 180});
    ASSERT_TRUE(fast.status.ok() && ref.status.ok());
    const RenderStats& f = fast.stats;
    EXPECT_EQ(f.triangles_in, 2u * 100 * 100);
    EXPECT_EQ(f.triangles_in, ref.stats.triangles_in);
    EXPECT_EQ(f.triangles_culled, ref.stats.triangles_culled);
    EXPECT_EQ(f.triangles_clipped, ref.stats.triangles_clipped);
    EXPECT_EQ(f.triangles_drawn, ref.stats.triangles_drawn);
    EXPECT_LE(f.triangles_culled, f.triangles_in);
    EXPECT_GT(f.tiles_touched, 0u);
    EXPECT_LE(f.tiles_touched, uint64_t(5 * 3));  // 320x180 in 64-pixel tiles
    EXPECT_EQ(f.threads, threads);
    EXPECT_GT(f.memory_bytes, size_t(320 * 180 * 12));  // at least the tiles' colour, depth, ids
    const RenderStats::Stages& st = f.stages;
    for (double ms : {st.prepare_ms, st.geometry_ms, st.setup_ms, st.raster_ms, st.resolve_ms})
      EXPECT_GE(ms, 0.0);
    EXPECT_GT(st.setup_ms + st.raster_ms, 0.0);
    EXPECT_LE(st.prepare_ms + st.geometry_ms + st.setup_ms + st.raster_ms + st.resolve_ms,
              f.milliseconds * 1.001 + 1e-3);
  }
}

// ---------------------------------------------------------------------------------------------
// Thread counts: tiles are rasterized in parallel; every count gives the reference's bytes.

TEST(Threads, EveryCountEqualsReference) {
  const std::vector<Isa> isas = availableIsas();
  const int counts[] = {1, 2, 3, 4, 7, 16};
  Checker checker;
  for (const Procedural& p : {kProcedural[0], kProcedural[2], kProcedural[4]}) {
    const SceneAndCamera s = makeProcedural(p, true);
    RenderOptions o;
    o.tile_size = 32;  // many tiles, so that every worker gets some
    const Output ref = renderReference(s.scene, s.camera, o, Target{320, 180});
    ASSERT_TRUE(ref.status.ok()) << ref.status.error;
    for (size_t i = 0; i < std::size(counts); ++i) {
      o.threads = counts[i];
      o.isa = isas[i % isas.size()];
      checker.check(ref, s.scene, s.camera, o,
                    std::string("scene ") + p.name + ", threads " + std::to_string(counts[i]));
    }
  }
  const uint32_t seeds = kLong ? 600 : 60;
  for (uint32_t seed = 1; seed <= seeds; ++seed) {
    const RandomCase rc = makeRandomCase(seed);
    const Output ref = renderReference(rc.scene, rc.camera, rc.options, rc.target);
    ASSERT_TRUE(ref.status.ok()) << "seed " << seed << ": " << ref.status.error;
    RenderOptions o = rc.options;
    o.threads = counts[seed % std::size(counts)];
    o.isa = isas[seed % isas.size()];
    checker.check(ref, rc.scene, rc.camera, o,
                  "random scene, seed " + std::to_string(seed) + ", threads " + std::to_string(o.threads));
  }
}

// Several application threads rendering the same const scene at once, each with its own
// framebuffer and worker threads: every frame still equals the reference.
TEST(Threads, ConcurrentCallersEqualReference) {
  const SceneAndCamera s = makeProcedural(kProcedural[0], true);
  RenderOptions o;
  o.tile_size = 32;
  const Target target{160, 90};
  const Output ref = renderReference(s.scene, s.camera, o, target);
  ASSERT_TRUE(ref.status.ok()) << ref.status.error;
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      RenderOptions mine = o;
      mine.path = RenderPath::kFast;
      mine.threads = 1 + c % 3;
      for (int frame = 0; frame < 4; ++frame) {
        const Output out = renderFrame(s.scene, s.camera, mine, target);
        if (!out.status.ok() || out.color != ref.color || out.depth != ref.depth) ++mismatches[c];
      }
    });
  for (std::thread& t : callers) t.join();
  for (int c = 0; c < 4; ++c) EXPECT_EQ(mismatches[c], 0) << "caller " << c;
}

}  // namespace
}  // namespace tessera
