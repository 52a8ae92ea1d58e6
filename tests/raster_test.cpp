// Rasterization-rule tests in the style of the Khronos CTS fill_rules cases.
//
// Coverage is observed through RenderOptions::coverage_count (incremented for every covered
// pixel before the depth test) with CullMode::kNone, so every triangle of a mesh counts. The
// camera `pixelCamera` maps world (x, y) straight to pixel coordinates (row 0 at the top), and
// for power-of-two framebuffers that mapping is exact in float, so expectations can be computed
// from the snapped (round-half-even, 1/256) vertex positions in integer arithmetic.
//
// The union of triangles that tile a polygon obeys the top-left rule as a whole: a pixel centre
// on its left or top boundary is in, on its right or bottom boundary out, and every centre inside
// is counted exactly once (the rule is equivalent to nudging the sample point by (+e, +e^2)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "tessera/render.h"
#include "tessera/scene.h"

namespace tessera {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Harness

// World x, y = pixel coordinates, row 0 at the top; window depth = 0.5 - 0.5 * z.
Camera pixelCamera(int width, int height) {
  Camera c;
  c.use_matrices = true;
  c.view = glm::mat4(1.0f);
  c.projection = glm::ortho(0.0f, float(width), float(height), 0.0f, -1.0f, 1.0f);
  return c;
}

// Positions are used as clip coordinates with w = 1 (NDC directly).
Camera clipCamera() {
  Camera c;
  c.use_matrices = true;
  return c;
}

struct TriMesh {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;

  uint32_t vertex(glm::vec3 p) {
    positions.push_back(p);
    return uint32_t(positions.size() - 1);
  }
  void tri(uint32_t a, uint32_t b, uint32_t c) { indices.insert(indices.end(), {a, b, c}); }
  void tri(glm::vec3 a, glm::vec3 b, glm::vec3 c) { tri(vertex(a), vertex(b), vertex(c)); }
  size_t triangleCount() const { return indices.size() / 3; }
};

Scene sceneOf(const TriMesh& m, const glm::mat4& world = glm::mat4(1.0f)) {
  Scene s;
  Primitive p;
  p.positions = m.positions;
  p.indices = m.indices;
  Mesh mesh;
  mesh.primitives.push_back(std::move(p));
  s.meshes.push_back(std::move(mesh));
  s.instances.push_back({0, world});
  return s;
}

struct Coverage {
  int width = 0, height = 0;
  std::vector<uint32_t> count;
  RenderStats stats;
  uint32_t at(int x, int y) const { return count[size_t(y) * width + x]; }
  uint64_t total() const {
    uint64_t t = 0;
    for (uint32_t c : count) t += c;
    return t;
  }
};

Coverage drawCoverage(const Scene& scene, const Camera& camera, int width, int height,
                      CullMode cull = CullMode::kNone) {
  Coverage c;
  c.width = width;
  c.height = height;
  c.count.assign(size_t(width) * height, 0);
  std::vector<uint8_t> color(size_t(width) * height * 4);
  FramebufferView fb;
  fb.color = color.data();
  fb.width = width;
  fb.height = height;
  fb.row_stride = size_t(width) * 4;
  RenderOptions o;
  o.cull = cull;
  o.coverage_count = c.count.data();
  const Status s = render(scene, camera, o, fb, &c.stats);
  EXPECT_TRUE(s.ok()) << s.error;
  return c;
}

Coverage drawPixels(const TriMesh& m, int width, int height, const glm::mat4& world = glm::mat4(1.0f),
                    CullMode cull = CullMode::kNone) {
  return drawCoverage(sceneOf(m, world), pixelCamera(width, height), width, height, cull);
}

// Round-half-to-even of v * 256: the 16.8 snap the rules are defined on.
int64_t snap(double v) { return int64_t(std::nearbyint(v * 256.0)); }
int64_t centre(int p) { return int64_t(p) * 256 + 128; }

// Compares a coverage with an expected count per pixel, reporting the first few differences.
template <typename Expected>
::testing::AssertionResult matches(const Coverage& c, Expected expected) {
  int bad = 0;
  std::ostringstream msg;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const uint32_t want = expected(x, y), got = c.at(x, y);
      if (want == got) continue;
      if (++bad <= 6) msg << " pixel (" << x << "," << y << ") count " << got << " want " << want << ";";
    }
  if (!bad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << bad << " pixels differ:" << msg.str();
}

// The tiled union is the snapped rectangle [x0, x1) x [y0, y1) (1/256 units, half-open).
::testing::AssertionResult tilesRect(const Coverage& c, int64_t x0, int64_t y0, int64_t x1,
                                     int64_t y1) {
  return matches(c, [&](int x, int y) -> uint32_t {
    return centre(x) >= x0 && centre(x) < x1 && centre(y) >= y0 && centre(y) < y1;
  });
}

::testing::AssertionResult everyPixelOnce(const Coverage& c) {
  return matches(c, [](int, int) -> uint32_t { return 1; });
}

// Orientation in 1/256 units (y down): > 0 when a, b, c turn clockwise on screen.
int64_t orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

// An independent model of the rule for one triangle, straight from its statement: snap, and a
// centre is covered when strictly inside, or exactly on an edge that is a top edge (horizontal,
// interior below) or a left edge (interior towards +x).
void modelTriangle(const glm::vec2 v[3], int width, int height, std::vector<uint32_t>* count) {
  int64_t x[3], y[3];
  for (int i = 0; i < 3; ++i) {
    x[i] = snap(v[i].x);
    y[i] = snap(v[i].y);
  }
  const int64_t area = orient(x[0], y[0], x[1], y[1], x[2], y[2]);
  if (area == 0) return;
  const int64_t sign = area > 0 ? 1 : -1;
  for (int py = 0; py < height; ++py)
    for (int px = 0; px < width; ++px) {
      bool in = true;
      for (int i = 0; i < 3 && in; ++i) {
        const int j = (i + 1) % 3, k = (i + 2) % 3;
        const int64_t e = sign * orient(x[i], y[i], x[j], y[j], centre(px), centre(py));
        if (e > 0) continue;
        if (e < 0) { in = false; continue; }
        const bool top = y[i] == y[j] && y[k] > y[i];
        // +x points inside when the edge function grows along +x: -(yj - yi) * sign > 0.
        const bool left = y[i] != y[j] && -(y[j] - y[i]) * sign > 0;
        in = top || left;
      }
      if (in) ++(*count)[size_t(py) * width + px];
    }
}

// ---------------------------------------------------------------------------------------------
// Mesh generators. Rectangles have corners on the 1/512 grid (exact in float through the pixel
// camera); interior vertices are jittered so shared edges run in every direction.

struct Rect {
  double x0, y0, x1, y1;
};

// A coordinate near v, of one of the kinds that stress the rules: a pixel centre, a 1/256 grid
// point, a 1/512 tie (snapping rounds half to even), or an arbitrary float.
float pickCoordinate(std::mt19937& rng, double v) {
  switch (rng() % 4) {
    case 0: return float(std::floor(v) + 0.5);
    case 1: return float(std::round(v * 256.0) / 256.0);
    case 2: return float((std::floor(v * 256.0) + 0.5) / 256.0);
    default: return float(v);
  }
}

enum class Winding { kCcw, kCw, kRandom };
enum class Diagonal { kMain, kAnti, kRandom };

void addTri(TriMesh& m, std::mt19937& rng, Winding w, uint32_t a, uint32_t b, uint32_t c) {
  const bool flip = w == Winding::kCw || (w == Winding::kRandom && (rng() & 1));
  if (flip) m.tri(a, c, b);
  else m.tri(a, b, c);
}

// nx x ny cells over r; interior vertices jittered by up to 0.12 of a cell plus the pick
// (cells >= 5 pixels keep every jittered quad convex, so either diagonal is valid); boundary
// vertices slide along their side only, so the union stays exactly r.
TriMesh gridMesh(std::mt19937& rng, Rect r, int nx, int ny, Diagonal diag, Winding wind,
                 bool jitter) {
  TriMesh m;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double cw = (r.x1 - r.x0) / nx, ch = (r.y1 - r.y0) / ny;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      double x = r.x0 + cw * i, y = r.y0 + ch * j;
      float fx = float(x), fy = float(y);
      if (i == 0) fx = float(r.x0);
      if (i == nx) fx = float(r.x1);
      if (j == 0) fy = float(r.y0);
      if (j == ny) fy = float(r.y1);
      if (jitter) {
        if (i != 0 && i != nx) fx = pickCoordinate(rng, x + 0.12 * cw * u(rng));
        if (j != 0 && j != ny) fy = pickCoordinate(rng, y + 0.12 * ch * u(rng));
      }
      m.vertex({fx, fy, 0.0f});
    }
  auto id = [nx](int i, int j) { return uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      const bool main = diag == Diagonal::kMain || (diag == Diagonal::kRandom && (rng() & 1));
      if (main) {
        addTri(m, rng, wind, a, b, c);
        addTri(m, rng, wind, a, c, d);
      } else {
        addTri(m, rng, wind, a, b, d);
        addTri(m, rng, wind, b, c, d);
      }
    }
  return m;
}

// A fan around an interior point of r through points along its perimeter (in order).
TriMesh rectFan(std::mt19937& rng, Rect r, int per_side, glm::vec2 hub, Winding wind) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<glm::vec2> ring;
  auto side = [&](glm::dvec2 from, glm::dvec2 to) {
    ring.push_back(glm::vec2(from));
    const bool vertical = from.x == to.x;
    const double a = vertical ? from.y : from.x, b = vertical ? to.y : to.x;
    // Pick first, then sort along the side: a pick can move a point past its neighbour.
    std::vector<float> t;
    for (int k = 0; k < per_side; ++k)
      t.push_back(std::clamp(pickCoordinate(rng, a + (b - a) * u(rng)), float(std::min(a, b)),
                             float(std::max(a, b))));
    std::sort(t.begin(), t.end());
    if (b < a) std::reverse(t.begin(), t.end());
    for (float c : t) ring.push_back(vertical ? glm::vec2(float(from.x), c) : glm::vec2(c, float(from.y)));
  };
  side({r.x0, r.y0}, {r.x1, r.y0});
  side({r.x1, r.y0}, {r.x1, r.y1});
  side({r.x1, r.y1}, {r.x0, r.y1});
  side({r.x0, r.y1}, {r.x0, r.y0});
  TriMesh m;
  const uint32_t h = m.vertex({hub, 0.0f});
  std::vector<uint32_t> ids;
  for (glm::vec2 p : ring) ids.push_back(m.vertex({p, 0.0f}));
  for (size_t k = 0; k < ids.size(); ++k) addTri(m, rng, wind, h, ids[k], ids[(k + 1) % ids.size()]);
  return m;
}

// A random triangulation of a random point set: start from the rectangle's two triangles and
// insert points one by one, splitting the triangle that strictly contains each. All in exact
// 1/256 integers, so the mesh is valid after snapping; it is full of slivers and long edges.
TriMesh insertionTriangulation(std::mt19937& rng, int64_t x0, int64_t y0, int64_t x1, int64_t y1,
                               int points, Winding wind) {
  struct P { int64_t x, y; };
  std::vector<P> pts = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  struct T { int a, b, c; };  // clockwise on screen: orient > 0
  std::vector<T> tris = {{0, 1, 2}, {0, 2, 3}};
  std::uniform_int_distribution<int64_t> ux(x0 + 1, x1 - 1), uy(y0 + 1, y1 - 1);
  for (int n = 0; n < points; ++n) {
    P p{ux(rng), uy(rng)};
    if (rng() % 3 == 0) p = {(p.x & ~int64_t(255)) + 128, (p.y & ~int64_t(255)) + 128};  // a centre
    if (!(p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1)) continue;
    for (size_t t = 0; t < tris.size(); ++t) {
      const P a = pts[tris[t].a], b = pts[tris[t].b], c = pts[tris[t].c];
      if (orient(a.x, a.y, b.x, b.y, p.x, p.y) > 0 && orient(b.x, b.y, c.x, c.y, p.x, p.y) > 0 &&
          orient(c.x, c.y, a.x, a.y, p.x, p.y) > 0) {
        const int i = int(pts.size());
        pts.push_back(p);
        const T old = tris[t];
        tris[t] = {old.a, old.b, i};
        tris.push_back({old.b, old.c, i});
        tris.push_back({old.c, old.a, i});
        break;
      }
    }
  }
  TriMesh m;
  for (const P& p : pts) m.vertex({float(double(p.x) / 256.0), float(double(p.y) / 256.0), 0.0f});
  for (const T& t : tris) addTri(m, rng, wind, uint32_t(t.a), uint32_t(t.b), uint32_t(t.c));
  return m;
}

TriMesh translated(TriMesh m, float dx, float dy) {
  for (glm::vec3& p : m.positions) p += glm::vec3(dx, dy, 0.0f);
  return m;
}

// Twice the summed unsigned area of the snapped triangles: equals twice the rectangle's area
// exactly when they tile it without overlap (a precondition of the generated meshes).
int64_t sumArea2(const TriMesh& m) {
  int64_t sum = 0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                    c = m.positions[m.indices[t + 2]];
    sum += std::abs(orient(snap(a.x), snap(a.y), snap(b.x), snap(b.y), snap(c.x), snap(c.y)));
  }
  return sum;
}
int64_t rectArea2(int64_t x0, int64_t y0, int64_t x1, int64_t y1) { return 2 * (x1 - x0) * (y1 - y0); }

// x -> width - x: a mirroring instance transform (det < 0).
glm::mat4 mirrorX(int width) {
  return glm::translate(glm::mat4(1.0f), glm::vec3(float(width), 0.0f, 0.0f)) *
         glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
}

const Winding kWindings[] = {Winding::kCcw, Winding::kCw, Winding::kRandom};

// ---------------------------------------------------------------------------------------------
// Shared-edge meshes

TEST(FillRules, QuadGridsTileTheirRectangleExactlyOnce) {
  constexpr int kW = 128, kH = 64;
  const Rect rects[] = {
      {3.5, 2.0 + 1.0 / 256, 120.0 + 1.0 / 512, 61.5},   // centres on left/bottom edges
      {0.0, 0.0, 128.0, 64.0},                          // the whole viewport
      {10.25, 7.5 + 3.0 / 512, 97.75, 40.0},            // a tie on the top edge
      {-20.0, -9.5, 150.0 + 5.0 / 512, 80.5},           // beyond the viewport
  };
  const Diagonal diags[] = {Diagonal::kMain, Diagonal::kAnti, Diagonal::kRandom};
  std::mt19937 rng(1234);
  for (const Rect& r : rects)
    for (Diagonal d : diags)
      for (Winding w : kWindings)
        for (bool jitter : {false, true}) {
          const TriMesh m = gridMesh(rng, r, 9, 6, d, w, jitter);
          SCOPED_TRACE(::testing::Message() << "rect " << r.x0 << "," << r.y0 << " " << r.x1 << ","
                                            << r.y1 << " diag " << int(d) << " winding " << int(w)
                                            << " jitter " << jitter);
          ASSERT_EQ(sumArea2(m), rectArea2(snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
          const Coverage c = drawPixels(m, kW, kH);
          EXPECT_TRUE(tilesRect(c, snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
          EXPECT_EQ(c.stats.triangles_in, m.triangleCount());
        }
}

TEST(FillRules, GridsAtSubpixelOffsetsAndMirrored) {
  constexpr int kW = 64, kH = 64;
  const double offsets[][2] = {{0, 0},           {1.0 / 256, 0},   {0, 1.0 / 512},
                               {0.5, 0.5},       {3.0 / 512, 0.25}, {0.75, 255.0 / 256},
                               {-1.0 / 512, 0.5 + 1.0 / 512}};
  const Rect base{4.0, 5.0, 58.0, 59.0};
  std::mt19937 rng(99);
  for (const auto& off : offsets)
    for (Winding w : kWindings)
      for (bool mirror : {false, true}) {
        const TriMesh m = translated(gridMesh(rng, base, 7, 8, Diagonal::kRandom, w, true),
                                     float(off[0]), float(off[1]));
        SCOPED_TRACE(::testing::Message() << "offset " << off[0] << "," << off[1] << " winding "
                                          << int(w) << " mirror " << mirror);
        Rect r{base.x0 + off[0], base.y0 + off[1], base.x1 + off[0], base.y1 + off[1]};
        ASSERT_EQ(sumArea2(m), rectArea2(snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
        if (mirror) r = {kW - r.x1, r.y0, kW - r.x0, r.y1};
        const Coverage c = drawPixels(m, kW, kH, mirror ? mirrorX(kW) : glm::mat4(1.0f));
        EXPECT_TRUE(tilesRect(c, snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
      }
}

TEST(FillRules, FullViewportNonPowerOfTwoEveryPixelOnce) {
  // 2/W is inexact here, but shared vertices transform identically: still watertight.
  std::mt19937 rng(7);
  for (auto size : {std::pair<int, int>{61, 37}, {97, 83}, {33, 65}})
    for (Winding w : kWindings) {
      const int kw = size.first, kh = size.second;
      const TriMesh m = gridMesh(rng, {0, 0, double(kw), double(kh)}, 6, 5, Diagonal::kRandom, w, true);
      SCOPED_TRACE(::testing::Message() << kw << "x" << kh << " winding " << int(w));
      EXPECT_TRUE(everyPixelOnce(drawPixels(m, kw, kh)));
    }
}

TEST(FillRules, FansAroundAnInteriorPointTileTheRectangle) {
  constexpr int kW = 64, kH = 64;
  std::mt19937 rng(2024);
  const Rect rects[] = {{0, 0, 64, 64}, {5.5, 3.0 + 1.0 / 512, 60.0 + 3.0 / 512, 50.5}};
  for (const Rect& r : rects)
    for (Winding w : kWindings)
      for (int trial = 0; trial < 4; ++trial) {
        std::uniform_real_distribution<double> ux(r.x0 + 2, r.x1 - 2), uy(r.y0 + 2, r.y1 - 2);
        glm::vec2 hub{pickCoordinate(rng, ux(rng)), pickCoordinate(rng, uy(rng))};
        if (trial == 0) hub = {20.5f, 30.5f};  // the hub exactly on a pixel centre
        const TriMesh m = rectFan(rng, r, 3 + trial * 4, hub, w);
        ASSERT_EQ(sumArea2(m), rectArea2(snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
        SCOPED_TRACE(::testing::Message() << "trial " << trial << " hub " << hub.x << "," << hub.y
                                          << " winding " << int(w));
        EXPECT_TRUE(tilesRect(drawPixels(m, kW, kH), snap(r.x0), snap(r.y0), snap(r.x1), snap(r.y1)));
      }
}

// A random strictly convex polygon (checked in snapped integers), fanned from a vertex (GL
// TRIANGLE_FAN) or around its vertex average: inside centres once, outside never, none twice.
TEST(FillRules, ConvexPolygonFans) {
  constexpr int kW = 64, kH = 64;
  std::mt19937 rng(31337);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int polygons = 0;
  while (polygons < 24) {
    const int n = 3 + int(rng() % 14);
    const double cx = 20 + 24 * u(rng), cy = 20 + 24 * u(rng), rad = 6 + 14 * u(rng);
    std::vector<glm::vec2> ring;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * (k + 0.5 * u(rng)) / n;
      ring.push_back({pickCoordinate(rng, cx + rad * std::cos(a)), pickCoordinate(rng, cy + rad * std::sin(a))});
    }
    std::vector<int64_t> sx, sy;
    for (glm::vec2 p : ring) {
      sx.push_back(snap(p.x));
      sy.push_back(snap(p.y));
    }
    bool convex = true;
    for (int k = 0; k < n; ++k) {
      const int a = k, b = (k + 1) % n, c = (k + 2) % n;
      if (orient(sx[a], sy[a], sx[b], sy[b], sx[c], sy[c]) <= 0) convex = false;
    }
    if (!convex) continue;  // quantisation made a reflex vertex: draw another polygon
    ++polygons;
    for (bool around_centre : {false, true})
      for (Winding w : kWindings) {
        TriMesh m;
        std::vector<uint32_t> ids;
        for (glm::vec2 p : ring) ids.push_back(m.vertex({p, 0.0f}));
        if (around_centre) {
          const uint32_t h = m.vertex({float(cx), float(cy), 0.0f});
          for (int k = 0; k < n; ++k) addTri(m, rng, w, h, ids[k], ids[(k + 1) % n]);
        } else {
          for (int k = 1; k + 1 < n; ++k) addTri(m, rng, w, ids[0], ids[k], ids[k + 1]);
        }
        const Coverage c = drawPixels(m, kW, kH);
        SCOPED_TRACE(::testing::Message() << "polygon " << polygons << " n " << n << " centre fan "
                                          << around_centre << " winding " << int(w));
        int64_t lo_x = sx[0], hi_x = sx[0], lo_y = sy[0], hi_y = sy[0];
        for (int k = 0; k < n; ++k) {
          lo_x = std::min(lo_x, sx[k]); hi_x = std::max(hi_x, sx[k]);
          lo_y = std::min(lo_y, sy[k]); hi_y = std::max(hi_y, sy[k]);
        }
        int bad = 0;
        for (int y = 0; y < kH; ++y)
          for (int x = 0; x < kW; ++x) {
            bool strictly_in = true, strictly_out = false;
            for (int k = 0; k < n; ++k) {
              const int j = (k + 1) % n;
              const int64_t e = orient(sx[k], sy[k], sx[j], sy[j], centre(x), centre(y));
              if (e <= 0) strictly_in = false;
              if (e < 0) strictly_out = true;
            }
            const bool outside_bbox = centre(x) < lo_x || centre(x) > hi_x || centre(y) < lo_y || centre(y) > hi_y;
            const uint32_t got = c.at(x, y);
            const bool ok = got <= 1 && (!strictly_in || got == 1) && (!strictly_out || got == 0) &&
                            (!outside_bbox || got == 0);
            if (!ok && ++bad <= 5)
              ADD_FAILURE() << "pixel (" << x << "," << y << ") count " << got << " inside " << strictly_in
                            << " outside " << strictly_out;
          }
        EXPECT_EQ(bad, 0);
      }
  }
}

TEST(FillRules, RandomInsertionTriangulationsAreWatertight) {
  constexpr int kW = 128, kH = 128;
  // Offsets on the 1/256 grid keep the slivers' snapped shapes (ties would move vertices).
  const int64_t offsets[][2] = {{0, 0}, {1, 0}, {0, 5}, {128, 128}, {37, 200}, {-129, 77}};
  std::mt19937 rng(5150);
  for (int trial = 0; trial < 6; ++trial)
    for (const auto& off : offsets) {
      const Winding w = kWindings[trial % 3];
      const bool full = trial % 2 == 0;
      const int64_t x0 = full ? 0 : 3 * 256 + 77, y0 = full ? 0 : 9 * 256 + 128;
      const int64_t x1 = full ? kW * 256 : 117 * 256 + 128, y1 = full ? kH * 256 : 120 * 256 + 3;
      const TriMesh m = translated(insertionTriangulation(rng, x0, y0, x1, y1, 160, w),
                                   float(off[0] / 256.0), float(off[1] / 256.0));
      SCOPED_TRACE(::testing::Message() << "trial " << trial << " offset " << off[0] << "," << off[1]
                                        << "/256 triangles " << m.triangleCount());
      ASSERT_EQ(sumArea2(m), rectArea2(x0 + off[0], y0 + off[1], x1 + off[0], y1 + off[1]));
      const Coverage c = drawPixels(m, kW, kH);
      EXPECT_TRUE(tilesRect(c, x0 + off[0], y0 + off[1], x1 + off[0], y1 + off[1]));
    }
}

// ---------------------------------------------------------------------------------------------
// Exact cases

TEST(FillRules, SquareThroughPixelCentresTopLeftInBottomRightOut) {
  // Edges at x = 4.5 and 8.5, y = 4.5 and 8.5 run through centres: columns/rows 4..7 are in.
  const glm::vec3 a{4.5f, 4.5f, 0}, b{8.5f, 4.5f, 0}, c{8.5f, 8.5f, 0}, d{4.5f, 8.5f, 0};
  for (int variant = 0; variant < 4; ++variant) {
    TriMesh m;
    const bool main_diag = variant & 1, cw = variant & 2;
    if (main_diag) {
      cw ? m.tri(a, c, b) : m.tri(a, b, c);
      cw ? m.tri(a, d, c) : m.tri(a, c, d);
    } else {
      cw ? m.tri(a, d, b) : m.tri(a, b, d);
      cw ? m.tri(b, d, c) : m.tri(b, c, d);
    }
    SCOPED_TRACE(::testing::Message() << "variant " << variant);
    const Coverage cov = drawPixels(m, 16, 16);
    EXPECT_TRUE(matches(cov, [](int x, int y) -> uint32_t { return x >= 4 && x <= 7 && y >= 4 && y <= 7; }));
  }
}

TEST(FillRules, HorizontalEdgeThroughCentresTopInBottomOut) {
  // The edge y = 5.5 through the centres of row 5: a top edge when the triangle lies below it.
  TriMesh below, above;
  below.tri({2.0f, 5.5f, 0}, {14.0f, 5.5f, 0}, {8.0f, 12.0f, 0});
  above.tri({2.0f, 5.5f, 0}, {8.0f, 0.0f, 0}, {14.0f, 5.5f, 0});
  const Coverage b = drawPixels(below, 16, 16), a = drawPixels(above, 16, 16);
  for (int x = 3; x <= 12; ++x) {
    EXPECT_EQ(b.at(x, 5), 1u) << "top edge centre x=" << x;
    EXPECT_EQ(a.at(x, 5), 0u) << "bottom edge centre x=" << x;
  }
  // Together they tile: row 5 exactly once.
  for (int x = 3; x <= 12; ++x) EXPECT_EQ(a.at(x, 5) + b.at(x, 5), 1u);
}

TEST(FillRules, VerticalEdgeThroughCentresLeftInRightOut) {
  TriMesh right_of, left_of;  // the edge x = 6.5 through the centres of column 6
  right_of.tri({6.5f, 1.0f, 0}, {13.0f, 8.0f, 0}, {6.5f, 15.0f, 0});
  left_of.tri({6.5f, 1.0f, 0}, {6.5f, 15.0f, 0}, {0.0f, 8.0f, 0});
  const Coverage r = drawPixels(right_of, 16, 16), l = drawPixels(left_of, 16, 16);
  for (int y = 2; y <= 13; ++y) {
    EXPECT_EQ(r.at(6, y), 1u) << "left edge centre y=" << y;
    EXPECT_EQ(l.at(6, y), 0u) << "right edge centre y=" << y;
  }
}

TEST(FillRules, SnapRoundsHalfToEven) {
  // Left edge at 10.5 + 1/512: a tie that rounds down to 10.5 (2688 is even) puts column 10's
  // centres on the left edge: in. At 10.5 + 3/512 it rounds up to 10.5 + 2/256: out.
  // Right edge at 20.5 + 1/512 rounds to 20.5: column 20 out (round-half-up would take it).
  auto rect = [](float x0, float x1) {
    TriMesh m;
    m.tri({x0, 2.0f, 0}, {x1, 2.0f, 0}, {x1, 12.0f, 0});
    m.tri({x0, 2.0f, 0}, {x1, 12.0f, 0}, {x0, 12.0f, 0});
    return drawPixels(m, 32, 16);
  };
  const Coverage a = rect(10.5f + 1.0f / 512, 20.5f + 1.0f / 512);
  const Coverage b = rect(10.5f + 3.0f / 512, 20.5f + 3.0f / 512);
  for (int y = 2; y < 12; ++y) {
    EXPECT_EQ(a.at(10, y), 1u);
    EXPECT_EQ(a.at(20, y), 0u);
    EXPECT_EQ(b.at(10, y), 0u);
    EXPECT_EQ(b.at(20, y), 1u);
  }
}

TEST(FillRules, CullBackFollowsMeshWindingAlsoWhenMirrored) {
  // Through the pixel camera (y flipped), counter-clockwise in GL window space is orient < 0 in
  // y-down numbers: front. A mirroring instance reverses the screen winding, and (glTF rule for
  // det < 0) the renderer compensates, so the mesh-space front face stays the front face.
  TriMesh front, back;
  front.tri({2, 2, 0}, {2, 12, 0}, {12, 2, 0});  // orient < 0 in y-down numbers
  back.tri({2, 2, 0}, {12, 2, 0}, {2, 12, 0});
  EXPECT_GT(drawPixels(front, 16, 16, glm::mat4(1.0f), CullMode::kBack).total(), 0u);
  EXPECT_EQ(drawPixels(back, 16, 16, glm::mat4(1.0f), CullMode::kBack).total(), 0u);
  EXPECT_GT(drawPixels(front, 16, 16, mirrorX(16), CullMode::kBack).total(), 0u);
  EXPECT_EQ(drawPixels(back, 16, 16, mirrorX(16), CullMode::kBack).total(), 0u);
  EXPECT_EQ(drawPixels(back, 16, 16, glm::mat4(1.0f), CullMode::kNone).total(),
            drawPixels(front, 16, 16, glm::mat4(1.0f), CullMode::kNone).total());
}

// ---------------------------------------------------------------------------------------------
// Small, thin and degenerate triangles

TEST(SmallTriangles, TinyTrianglesCoverOnlyTheCentreTheyContain) {
  TriMesh around;  // contains (10.5, 10.5) strictly
  around.tri({10.3f, 10.3f, 0}, {10.8f, 10.4f, 0}, {10.4f, 10.8f, 0});
  EXPECT_TRUE(matches(drawPixels(around, 16, 16), [](int x, int y) -> uint32_t { return x == 10 && y == 10; }));

  TriMesh between;  // inside pixel (10, 10) but away from its centre
  between.tri({10.6f, 10.6f, 0}, {10.9f, 10.6f, 0}, {10.6f, 10.9f, 0});
  EXPECT_EQ(drawPixels(between, 16, 16).total(), 0u);

  // One snap unit, the centre at its top-left corner (on a top and a left edge): covered.
  const float e = 1.0f / 256;
  TriMesh corner_in, corner_out;
  corner_in.tri({10.5f, 10.5f, 0}, {10.5f + e, 10.5f, 0}, {10.5f, 10.5f + e, 0});
  corner_out.tri({10.5f, 10.5f, 0}, {10.5f - e, 10.5f, 0}, {10.5f, 10.5f - e, 0});
  EXPECT_TRUE(matches(drawPixels(corner_in, 16, 16), [](int x, int y) -> uint32_t { return x == 10 && y == 10; }));
  EXPECT_EQ(drawPixels(corner_out, 16, 16).total(), 0u);

  // Smaller than a snap unit: collapses to a point, draws nothing even over a centre.
  TriMesh collapsed;
  collapsed.tri({10.5f, 10.5f, 0}, {10.5f + 1e-4f, 10.5f, 0}, {10.5f, 10.5f + 1e-4f, 0});
  const Coverage c = drawPixels(collapsed, 16, 16);
  EXPECT_EQ(c.total(), 0u);
  EXPECT_EQ(c.stats.triangles_drawn, 0u);
}

TEST(SmallTriangles, RandomSmallAndThinTrianglesMatchTheRuleModel) {
  constexpr int kW = 32, kH = 32;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(2.0, 30.0), small(-1.5, 1.5), thin(-0.02, 0.02);
  for (int trial = 0; trial < 300; ++trial) {
    glm::vec2 v[3];
    const glm::dvec2 o{pos(rng), pos(rng)};
    for (int i = 0; i < 3; ++i) {
      glm::dvec2 p = o + glm::dvec2(small(rng), small(rng));
      if (trial % 3 == 1) {  // a sliver: nearly collinear, long
        const double t = i == 0 ? 0.0 : (i == 1 ? 1.0 : 0.5);
        const glm::dvec2 dir{small(rng) * 6, small(rng) * 6};
        p = o + dir * t + glm::dvec2(thin(rng), thin(rng));
      }
      v[i] = {pickCoordinate(rng, p.x), pickCoordinate(rng, p.y)};
    }
    TriMesh m;
    m.tri({v[0], 0.0f}, {v[1], 0.0f}, {v[2], 0.0f});
    std::vector<uint32_t> want(size_t(kW) * kH, 0);
    modelTriangle(v, kW, kH, &want);
    const Coverage c = drawPixels(m, kW, kH);
    EXPECT_TRUE(matches(c, [&](int x, int y) { return want[size_t(y) * kW + x]; }))
        << "trial " << trial << ": (" << v[0].x << "," << v[0].y << ") (" << v[1].x << "," << v[1].y
        << ") (" << v[2].x << "," << v[2].y << ")";
  }
}

TEST(SmallTriangles, DegenerateTrianglesDrawNothing) {
  TriMesh m;
  m.tri({1.5f, 1.5f, 0}, {8.5f, 8.5f, 0}, {15.5f, 15.5f, 0});  // collinear through centres
  m.tri({3.0f, 3.0f, 0}, {3.0f, 3.0f, 0}, {12.0f, 7.0f, 0});   // repeated vertex
  m.tri({5.5f, 5.5f, 0}, {5.5f, 5.5f, 0}, {5.5f, 5.5f, 0});    // a point on a centre
  m.tri({0.5f, 9.5f, 0}, {15.5f, 9.5f, 0}, {7.5f, 9.5f, 0});   // horizontal line of centres
  m.tri({4.5f, 0.5f, 0}, {4.5f, 15.5f, 0}, {4.5f, 3.0f, 0});   // vertical line of centres
  const uint32_t v = m.vertex({9.0f, 2.0f, 0});
  m.tri(v, v, v);                                              // one index three times
  const Coverage c = drawPixels(m, 16, 16);
  EXPECT_EQ(c.total(), 0u);
  EXPECT_EQ(c.stats.triangles_in, 6u);
  EXPECT_EQ(c.stats.triangles_drawn, 0u);
  EXPECT_EQ(c.stats.triangles_culled, 6u);
}

TEST(SmallTriangles, NonFinitePositionsDrawNothingAndSpareTheRest) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  TriMesh m;
  // A valid triangle sharing a vertex with the poisoned ones.
  const uint32_t a = m.vertex({1, 1, 0}), b = m.vertex({1, 15, 0}), c = m.vertex({15, 1, 0});
  m.tri(a, b, c);
  const glm::vec3 bad[] = {{nan, 5, 0}, {5, nan, 0}, {5, 5, nan}, {inf, 5, 0}, {-inf, 5, 0},
                           {5, inf, 0}, {5, 5, -inf}, {nan, nan, nan}};
  for (const glm::vec3& p : bad) {
    const uint32_t x = m.vertex(p);
    m.tri(a, x, c);
    m.tri(x, m.vertex({14, 14, 0}), m.vertex({3, 14, 0}));
  }
  TriMesh valid;
  valid.tri({1, 1, 0}, {1, 15, 0}, {15, 1, 0});
  const Coverage got = drawPixels(m, 16, 16), want = drawPixels(valid, 16, 16);
  EXPECT_GT(want.total(), 50u);
  EXPECT_EQ(got.count, want.count);
  EXPECT_EQ(got.stats.triangles_drawn, 1u);

  // Non-finite clip coordinates through a projection, too: nothing, and no crash.
  Camera cam = clipCamera();
  TriMesh all_bad;
  all_bad.tri({nan, 0, 0}, {1, 1, 0}, {0, 1, 0});
  all_bad.tri({inf, -inf, 0}, {inf, inf, 0}, {-inf, inf, 0});
  EXPECT_EQ(drawCoverage(sceneOf(all_bad), cam, 16, 16).total(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Huge triangles, the guard band and the near plane

// Two triangles (or a fan of four) whose vertices are at +-scale in clip space (w = 1) and that
// tile the whole viewport; the guard band is at +-32768 pixels, so all of them are clipped.
// 16384 x 2 has the narrowest guard band in NDC (x within +-2).
::testing::AssertionResult hugeTilingCovers(float s, int variant, int width, int height) {
  TriMesh m;
  const glm::vec3 p0{-s, -s, 0}, p1{s * 0.7f, -s, 0}, p2{s, s * 1.3f, 0}, p3{-s * 1.1f, s, 0};
  const bool cw = variant & 1;
  if (variant < 2) {
    cw ? m.tri(p0, p2, p1) : m.tri(p0, p1, p2);
    cw ? m.tri(p0, p3, p2) : m.tri(p0, p2, p3);
  } else {  // a fan around an off-centre interior point: four clipped triangles
    const glm::vec3 hub{0.13f, -0.27f, 0};
    const glm::vec3 ring[4] = {p0, p1, p2, p3};
    for (int k = 0; k < 4; ++k)
      cw ? m.tri(hub, ring[(k + 1) % 4], ring[k]) : m.tri(hub, ring[k], ring[(k + 1) % 4]);
  }
  const Coverage c = drawCoverage(sceneOf(m), clipCamera(), width, height);
  ::testing::AssertionResult r = everyPixelOnce(c);
  if (!r) r << " (scale " << s << ", variant " << variant << ", " << width << "x" << height << ")";
  return r;
}

const std::pair<int, int> kHugeSizes[] = {{64, 64}, {61, 37}, {16384, 2}};

TEST(Clipping, HugeTrianglesBeyondTheGuardBandTileTheViewport) {
  for (float s : {4.0f, 600.0f, 1e5f, 1e6f, 1e7f, 1e9f})
    for (int variant = 0; variant < 4; ++variant)
      for (auto size : kHugeSizes) EXPECT_TRUE(hugeTilingCovers(s, variant, size.first, size.second));
}

TEST(Clipping, ExtremeTrianglesTileTheViewport) {
  // Clip coordinates far beyond float precision of the guard band: the clipped polygon must
  // still be the guard band square (or at least contain the viewport).
  for (float s : {1e10f, 1e12f, 1e15f, 1e20f, 1e30f})
    for (int variant = 0; variant < 4; ++variant)
      for (auto size : kHugeSizes) EXPECT_TRUE(hugeTilingCovers(s, variant, size.first, size.second));
}

TEST(Clipping, HugeFiniteWorldCoordinates) {
  // Vertices near FLT_MAX / 4 through the pixel camera: the edges from (8, 40) to the far
  // vertices are nearly horizontal, so rows 11..38 are covered and rows outside 9..40 are not.
  const float big = std::numeric_limits<float>::max() / 4;
  TriMesh m;
  m.tri({big, 10.0f, 0}, {-big, 10.0f, 0}, {8.0f, 40.0f, 0});
  const Coverage c = drawPixels(m, 64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      if (y >= 11 && y <= 38) {
        EXPECT_EQ(c.at(x, y), 1u) << x << "," << y;
      }
      if (y < 9 || y > 40) {
        EXPECT_EQ(c.at(x, y), 0u) << x << "," << y;
      }
      EXPECT_LE(c.at(x, y), 1u);
    }
}

// A horizontal camera at height h over a ground plane that extends behind the eye: the plane
// crosses the near plane, and the far plane cuts it at eye depth zfar. A pixel row is covered iff
// its centre ray hits the ground closer than zfar: y_ndc < -h / (zfar * tan(fovy / 2)).
struct GroundView {
  static constexpr int kW = 64, kH = 48;
  static constexpr double kHeight = 1.7, kFovy = 60.0, kNear = 0.1, kFar = 50.0;
  static Camera camera() {
    Camera c;
    c.eye = {0.0f, float(kHeight), 0.0f};
    c.target = {0.0f, float(kHeight), -1.0f};
    c.fovy_degrees = float(kFovy);
    c.znear = float(kNear);
    c.zfar = float(kFar);
    return c;
  }
  static bool rowCovered(int py) {
    const double y_ndc = 1.0 - 2.0 * (py + 0.5) / kH;
    return y_ndc < -kHeight / (kFar * std::tan(kFovy * kPi / 360.0));
  }
};

TEST(Clipping, GroundPlaneCrossingTheNearPlaneCoversBelowTheHorizon) {
  int covered_rows = 0;
  for (int py = 0; py < GroundView::kH; ++py) covered_rows += GroundView::rowCovered(py);
  ASSERT_GT(covered_rows, 10);
  ASSERT_LT(covered_rows, GroundView::kH - 10);
  // One big quad (x +-100, z from 20 behind the eye to 200 ahead, beyond zfar).
  for (Winding w : {Winding::kCcw, Winding::kCw}) {
    TriMesh m;
    const glm::vec3 a{-100, 0, 20}, b{100, 0, 20}, c{100, 0, -200}, d{-100, 0, -200};
    w == Winding::kCw ? m.tri(a, c, b) : m.tri(a, b, c);
    w == Winding::kCw ? m.tri(a, d, c) : m.tri(a, c, d);
    const Coverage cov = drawCoverage(sceneOf(m), GroundView::camera(), GroundView::kW, GroundView::kH);
    EXPECT_TRUE(matches(cov, [](int, int y) -> uint32_t { return GroundView::rowCovered(y); }));
    EXPECT_GT(cov.stats.triangles_clipped, 0u);
  }
  // A nonuniform grid with rows of vertices behind the eye, between the eye and the near
  // plane, and past the far plane: still watertight.
  const float xs[] = {-100, -30, -3, -0.5f, 0, 0.7f, 4, 30, 100};
  const float zs[] = {20, 3, 0.5f, 0.05f, -0.05f, -0.2f, -1, -5, -20, -49, -60, -200};
  std::mt19937 rng(8);
  for (Winding w : kWindings) {
    TriMesh m;
    const int nx = int(std::size(xs)), nz = int(std::size(zs));
    for (float z : zs)
      for (float x : xs) m.vertex({x, 0.0f, z});
    for (int j = 0; j + 1 < nz; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const uint32_t a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
        if ((i + j) & 1) { addTri(m, rng, w, a, b, c); addTri(m, rng, w, a, c, d); }
        else { addTri(m, rng, w, a, b, d); addTri(m, rng, w, b, c, d); }
      }
    SCOPED_TRACE(::testing::Message() << "grid winding " << int(w));
    const Coverage cov = drawCoverage(sceneOf(m), GroundView::camera(), GroundView::kW, GroundView::kH);
    EXPECT_TRUE(matches(cov, [](int, int y) -> uint32_t { return GroundView::rowCovered(y); }));
  }
}

TEST(Clipping, WallCrossingTheNearPlaneCoversEveryPixelOnce) {
  // The plane z = -2 - 1.2 x seen from the origin (fovy 45, square): every centre ray hits it at
  // eye depth 2 / (1 - 1.2 a) in [1.3, 4], |a| <= tan(22.5 deg); for x < -1.58 it passes behind
  // the near plane (and far behind the eye), where the triangles are clipped.
  Camera cam;
  cam.eye = {0, 0, 0};
  cam.target = {0, 0, -1};
  cam.fovy_degrees = 45.0f;
  cam.znear = 0.1f;
  cam.zfar = 100.0f;
  const float xs[] = {-1000, -50, -5, -1.6f, -1.55f, -1, -0.3f, 0, 0.4f, 1.1f, 3, 1000};
  const float ys[] = {-1000, -2, -0.7f, 0, 0.5f, 1.3f, 1000};
  std::mt19937 rng(77);
  for (Winding w : kWindings) {
    TriMesh m;
    const int nx = int(std::size(xs)), ny = int(std::size(ys));
    for (float y : ys)
      for (float x : xs) m.vertex({x, y, -2.0f - 1.2f * x});
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const uint32_t a = j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
        if (rng() & 1) { addTri(m, rng, w, a, b, c); addTri(m, rng, w, a, c, d); }
        else { addTri(m, rng, w, a, b, d); addTri(m, rng, w, b, c, d); }
      }
    SCOPED_TRACE(::testing::Message() << "winding " << int(w));
    for (auto size : {std::pair<int, int>{64, 64}, {50, 50}}) {
      const Coverage cov = drawCoverage(sceneOf(m), cam, size.first, size.second);
      EXPECT_TRUE(everyPixelOnce(cov));
      EXPECT_GT(cov.stats.triangles_clipped, 0u);
    }
  }
}

TEST(Clipping, TrianglesBehindTheCameraDrawNothing) {
  Camera cam;
  cam.eye = {0, 0, 0};
  cam.target = {0, 0, -1};
  TriMesh m;
  m.tri({-1, -1, 2}, {1, -1, 2}, {0, 1, 2});            // behind, would project "in view"
  m.tri({-50, -50, 0.5f}, {50, -50, 5}, {0, 50, 30});   // all behind, huge
  m.tri({-1, -1, 0.01f}, {1, -1, 0.01f}, {0, 1, 0.01f});  // between the eye and the near plane
  m.tri({-1, -1, -0.02f}, {1, -1, -0.02f}, {0, 1, -0.02f});  // in front of the eye, before znear
  const Coverage c = drawCoverage(sceneOf(m), cam, 32, 32);
  EXPECT_EQ(c.total(), 0u);
  EXPECT_EQ(c.stats.triangles_drawn, 0u);
  EXPECT_EQ(c.stats.triangles_culled, 4u);
}

// ---------------------------------------------------------------------------------------------
// Depth

struct ColorFrame {
  int width, height;
  std::vector<uint8_t> color;
  std::vector<float> depth;
  RenderStats stats;
  Status status;
  const uint8_t* px(int x, int y) const { return &color[(size_t(y) * width + x) * 4]; }
  float z(int x, int y) const { return depth[size_t(y) * width + x]; }
};

// Unlit (ka = 1, ambient 1, no lights, linear output): a pixel's colour is its base colour.
ColorFrame drawUnlit(const Scene& scene, const Camera& cam, int width, int height) {
  ColorFrame f{width, height, std::vector<uint8_t>(size_t(width) * height * 4),
               std::vector<float>(size_t(width) * height), {}, {}};
  FramebufferView fb;
  fb.color = f.color.data();
  fb.width = width;
  fb.height = height;
  fb.row_stride = size_t(width) * 4;
  fb.depth = f.depth.data();
  fb.depth_row_stride = size_t(width) * 4;
  RenderOptions o;
  o.cull = CullMode::kNone;
  o.srgb = false;
  o.phong.ka = 1.0f;
  f.status = render(scene, cam, o, fb, &f.stats);
  EXPECT_TRUE(f.status.ok()) << f.status.error;
  return f;
}

// Quads (pixel coordinates, at depth z each) drawn in order, each with its own colour.
Scene coloredQuads(const std::vector<std::pair<Rect, float>>& quads, const std::vector<glm::vec3>& colors) {
  Scene s;
  Mesh mesh;
  for (size_t i = 0; i < quads.size(); ++i) {
    const Rect& r = quads[i].first;
    const float z = quads[i].second;
    Primitive p;
    p.positions = {{float(r.x0), float(r.y0), z}, {float(r.x1), float(r.y0), z},
                   {float(r.x1), float(r.y1), z}, {float(r.x0), float(r.y1), z}};
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = int(i);
    Material m;
    m.base_color = glm::vec4(colors[i], 1.0f);
    s.materials.push_back(m);
    mesh.primitives.push_back(p);
  }
  s.meshes.push_back(mesh);
  s.instances.push_back({0, glm::mat4(1.0f)});
  s.ambient = glm::vec3(1.0f);
  return s;
}

TEST(Depth, LessWithEqualDepthKeepsTheFirstDrawn) {
  const glm::vec3 red{1, 0, 0}, green{0, 1, 0}, blue{0, 0, 1};
  const Rect full{0, 0, 16, 16}, half{0, 0, 8, 16};
  const Camera cam = pixelCamera(16, 16);
  // red then green at the same depth: red everywhere; then blue nearer on the left half
  // (drawn last) wins there, and a farther grey quad drawn after everything loses.
  const Scene s = coloredQuads({std::make_pair(full, 0.0f), std::make_pair(full, 0.0f),
                                std::make_pair(half, 0.5f), std::make_pair(full, -0.5f)},
                               {red, green, blue, glm::vec3(0.5f)});
  const ColorFrame f = drawUnlit(s, cam, 16, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const uint8_t* p = f.px(x, y);
      if (x < 8) {
        EXPECT_EQ(p[0], 0); EXPECT_EQ(p[1], 0); EXPECT_EQ(p[2], 255);
      } else {
        EXPECT_EQ(p[0], 255); EXPECT_EQ(p[1], 0); EXPECT_EQ(p[2], 0);
      }
    }
  // The same with the order of the equal quads swapped: green wins.
  const Scene g = coloredQuads({std::make_pair(full, 0.0f), std::make_pair(full, 0.0f)}, {green, red});
  const ColorFrame fg = drawUnlit(g, cam, 16, 16);
  EXPECT_EQ(fg.px(5, 5)[1], 255);
  EXPECT_EQ(fg.px(5, 5)[0], 0);
  EXPECT_EQ(f.stats.pixels_shaded, 16u * 16u + 8u * 16u);
}

TEST(Depth, OrthographicDepthIsExact) {
  const Camera cam = pixelCamera(32, 32);
  for (float z : {0.0f, -0.25f, 0.3f, 0.99f, -0.9f}) {
    const ColorFrame f =
        drawUnlit(coloredQuads({std::make_pair(Rect{4, 4, 28, 20}, z)}, {glm::vec3(1)}), cam, 32, 32);
    const float want = (-z) * 0.5f + 0.5f;  // glm::ortho(.., -1, 1): z_ndc = -z
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const bool in = x >= 4 && x < 28 && y >= 4 && y < 20;
        EXPECT_EQ(f.z(x, y), in ? want : 1.0f) << x << "," << y << " z " << z;
      }
  }
  // A tilted plane z = 0.5 - x / 64 + y / 128 (linear in screen space under ortho).
  Scene s;
  Primitive p;
  auto zf = [](double x, double y) { return 0.5 - x / 64.0 + y / 128.0; };
  for (auto xy : {glm::vec2{0, 0}, {32, 0}, {32, 32}, {0, 32}})
    p.positions.push_back({xy, float(zf(xy.x, xy.y))});
  p.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back({"tilt", {p}});
  s.instances.push_back({0, glm::mat4(1.0f)});
  const ColorFrame f = drawUnlit(s, cam, 32, 32);
  double max_err = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      max_err = std::max(max_err, std::abs(f.z(x, y) - (0.5 - 0.5 * zf(x + 0.5, y + 0.5))));
  EXPECT_LT(max_err, 4e-7);
}

TEST(Depth, PerspectiveDepthMatchesTheAnalyticPlane) {
  // A 90-degree projection written out (x_clip = x, y_clip = y, w = -z) so that vertices at
  // power-of-two depths project exactly onto the 1/256 grid: no snapping error in the oracle.
  const double n = 0.5, fa = 16.0;
  glm::mat4 proj(0.0f);
  proj[0][0] = 1.0f;
  proj[1][1] = 1.0f;
  proj[2][2] = float(-(fa + n) / (fa - n));
  proj[2][3] = -1.0f;
  proj[3][2] = float(-2.0 * fa * n / (fa - n));
  Camera cam;
  cam.use_matrices = true;
  cam.projection = proj;
  constexpr int kS = 64;
  // (ndc x, ndc y, eye depth) per vertex: a tilted triangle and a fronto-parallel one at depth 2.
  const double tris[2][3][3] = {{{-0.875, -0.75, 1.0}, {0.9375, -0.5, 2.0}, {-0.25, 0.875, 4.0}},
                                {{-1.0, -1.0, 2.0}, {1.0, -1.0, 2.0}, {1.0, 1.0, 2.0}}};
  for (const auto& t : tris) {
    Scene s;
    Primitive p;
    glm::dvec3 world[3];
    for (int i = 0; i < 3; ++i) {
      world[i] = {t[i][0] * t[i][2], t[i][1] * t[i][2], -t[i][2]};
      p.positions.push_back(glm::vec3(world[i]));
    }
    p.indices = {0, 1, 2};
    s.meshes.push_back({"tri", {p}});
    s.instances.push_back({0, glm::mat4(1.0f)});
    const ColorFrame f = drawUnlit(s, cam, kS, kS);
    const glm::dvec3 normal = glm::cross(world[1] - world[0], world[2] - world[0]);
    int checked = 0;
    double max_err = 0;
    for (int y = 0; y < kS; ++y)
      for (int x = 0; x < kS; ++x) {
        if (f.z(x, y) == 1.0f) continue;
        // The centre ray (a, b, -1) meets the plane at eye depth d; window z from the matrix.
        const glm::dvec3 dir{(x + 0.5) / 32.0 - 1.0, 1.0 - (y + 0.5) / 32.0, -1.0};
        const double d = glm::dot(normal, world[0]) / glm::dot(normal, dir);
        const double z_ndc = (-(fa + n) / (fa - n) * -d - 2.0 * fa * n / (fa - n)) / d;
        max_err = std::max(max_err, std::abs(f.z(x, y) - (0.5 * z_ndc + 0.5)));
        ++checked;
      }
    EXPECT_GT(checked, 300);
    EXPECT_LT(max_err, 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Framebuffer

Scene colorTriangleScene() {
  // Covers the left-top half of any viewport through clipCamera; colour (1, 0.5, 0.25).
  Scene s = coloredQuads({}, {});
  Primitive p;
  p.positions = {{-1, -1, 0}, {-1, 3, 0}, {3, -1, 0}};  // covers the whole viewport
  p.indices = {0, 1, 2};
  p.material = 0;
  Material m;
  m.base_color = {1.0f, 0.5f, 0.25f, 1.0f};
  s.materials.push_back(m);
  s.meshes[0].primitives.push_back(p);
  return s;
}

FramebufferView viewOf(std::vector<uint8_t>& bytes, int w, int h, size_t stride,
                       PixelFormat format = PixelFormat::kRGBA8) {
  FramebufferView fb;
  fb.color = bytes.data();
  fb.width = w;
  fb.height = h;
  fb.row_stride = stride;
  fb.format = format;
  return fb;
}

RenderOptions unlitOptions() {
  RenderOptions o;
  o.cull = CullMode::kNone;
  o.srgb = false;
  o.phong.ka = 1.0f;
  return o;
}

TEST(Framebuffer, Bgra8SwapsRedAndBlue) {
  const Scene s = colorTriangleScene();
  std::vector<uint8_t> rgba(8 * 4 * 4), bgra(8 * 4 * 4);
  ASSERT_TRUE(render(s, clipCamera(), unlitOptions(), viewOf(rgba, 8, 4, 32)).ok());
  ASSERT_TRUE(render(s, clipCamera(), unlitOptions(), viewOf(bgra, 8, 4, 32, PixelFormat::kBGRA8)).ok());
  EXPECT_EQ(rgba[0], 255);
  EXPECT_EQ(rgba[1], 128);  // round-half-even of 127.5
  EXPECT_EQ(rgba[2], 64);   // 63.75
  for (size_t i = 0; i < rgba.size(); i += 4) {
    EXPECT_EQ(bgra[i + 0], rgba[i + 2]);
    EXPECT_EQ(bgra[i + 1], rgba[i + 1]);
    EXPECT_EQ(bgra[i + 2], rgba[i + 0]);
    EXPECT_EQ(bgra[i + 3], 255);
    EXPECT_EQ(rgba[i + 3], 255);
  }
}

TEST(Framebuffer, RowPaddingIsLeftUntouched) {
  const Scene s = colorTriangleScene();
  constexpr int kW = 7, kH = 5;
  constexpr size_t kStride = kW * 4 + 13;
  std::vector<uint8_t> bytes(kStride * kH, 0xAB);
  ASSERT_TRUE(render(s, clipCamera(), unlitOptions(), viewOf(bytes, kW, kH, kStride)).ok());
  for (int y = 0; y < kH; ++y)
    for (size_t i = 0; i < kStride; ++i) {
      const uint8_t b = bytes[y * kStride + i];
      if (i >= kW * 4) EXPECT_EQ(b, 0xAB) << "padding row " << y << " byte " << i;
      else EXPECT_EQ(b, (i % 4 == 0 || i % 4 == 3) ? 255 : (i % 4 == 1 ? 128 : 64));
    }
  // Depth with its own padded stride: padding untouched, pixels written.
  std::vector<float> depth(kH * 10, -7.0f);
  FramebufferView fb = viewOf(bytes, kW, kH, kStride);
  fb.depth = depth.data();
  fb.depth_row_stride = 10 * sizeof(float);
  ASSERT_TRUE(render(s, clipCamera(), unlitOptions(), fb).ok());
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < 10; ++x) EXPECT_EQ(depth[y * 10 + x], x < kW ? 0.5f : -7.0f);
}

TEST(Framebuffer, OneByOne) {
  std::vector<uint8_t> px(4, 0);
  ASSERT_TRUE(render(colorTriangleScene(), clipCamera(), unlitOptions(), viewOf(px, 1, 1, 4)).ok());
  EXPECT_EQ(px[0], 255);
  EXPECT_EQ(px[1], 128);
  EXPECT_EQ(px[2], 64);
  // A triangle that misses the only centre leaves the clear colour.
  TriMesh m;
  m.tri({0.6f, 0.6f, 0}, {1.0f, 0.6f, 0}, {0.6f, 1.0f, 0});
  uint32_t count = 0;
  RenderOptions o = unlitOptions();
  o.coverage_count = &count;
  ASSERT_TRUE(render(sceneOf(m), pixelCamera(1, 1), o, viewOf(px, 1, 1, 4)).ok());
  EXPECT_EQ(count, 0u);
  EXPECT_EQ(px[0], 0);
  EXPECT_EQ(px[3], 255);
}

TEST(Framebuffer, InvalidViewsAreRejectedAndNothingIsWritten) {
  const Scene s = colorTriangleScene();
  std::vector<uint8_t> bytes(64 * 64 * 4, 0x5A);
  const std::vector<uint8_t> untouched = bytes;
  std::vector<float> depth(64 * 64, 3.0f);
  std::vector<FramebufferView> bad;
  FramebufferView null_color = viewOf(bytes, 8, 8, 32);
  null_color.color = nullptr;
  bad.push_back(null_color);
  bad.push_back(viewOf(bytes, 0, 8, 32));
  bad.push_back(viewOf(bytes, 8, 0, 32));
  bad.push_back(viewOf(bytes, -3, 8, 32));
  bad.push_back(viewOf(bytes, 16385, 1, 16385 * 4));
  bad.push_back(viewOf(bytes, 1, 16385, 4));
  bad.push_back(viewOf(bytes, 8, 8, 31));  // stride < 4 * width
  FramebufferView short_depth = viewOf(bytes, 8, 8, 32);
  short_depth.depth = depth.data();
  short_depth.depth_row_stride = 31;
  bad.push_back(short_depth);
  for (size_t i = 0; i < bad.size(); ++i) {
    const Status st = render(s, clipCamera(), unlitOptions(), bad[i]);
    EXPECT_FALSE(st.ok()) << "view " << i;
    EXPECT_FALSE(st.error.empty()) << "view " << i;
  }
  EXPECT_EQ(bytes, untouched);
  EXPECT_EQ(depth, std::vector<float>(64 * 64, 3.0f));
}

}  // namespace
}  // namespace tessera
