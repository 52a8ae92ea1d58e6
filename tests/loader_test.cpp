// glTF loader, generateNormals and sceneBounds. Test files are generated with tinygltf's
// writer into a per-process temp folder; the shared Khronos assets are checked when present.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "tessera/gltf.h"
#include "tessera/scene.h"

namespace tessera {
namespace {

// A level's texels row by row (levels store them in 4x4 blocks).
std::vector<uint8_t> rowMajor(const tessera::MipLevel& l) {
  std::vector<uint8_t> out;
  for (int y = 0; y < l.height; ++y)
    for (int x = 0; x < l.width; ++x) out.insert(out.end(), l.texel(x, y), l.texel(x, y) + 4);
  return out;
}

namespace fs = std::filesystem;

constexpr int kU8 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kU16 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kU32 = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kF32 = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kScalar = TINYGLTF_TYPE_SCALAR;
constexpr int kVec2 = TINYGLTF_TYPE_VEC2;
constexpr int kVec3 = TINYGLTF_TYPE_VEC3;
constexpr int kVec4 = TINYGLTF_TYPE_VEC4;

fs::path tempDirPath() {
  // One folder per process: ctest runs the tests of this binary in parallel processes.
  return fs::path(testing::TempDir()) / ("tessera_loader_test_" + std::to_string(::getpid()));
}

fs::path tempDir() {
  static const fs::path dir = [] {
    fs::create_directories(tempDirPath());
    return tempDirPath();
  }();
  return dir;
}

// Removes the generated files when the test program ends.
class TempDirCleanup : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(tempDirPath(), ec);
  }
};
const testing::Environment* const kCleanup = testing::AddGlobalTestEnvironment(new TempDirCleanup);

std::string tempPath(const std::string& name) { return (tempDir() / name).string(); }

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

bool anyContains(const std::vector<std::string>& lines, const std::string& needle) {
  for (const auto& l : lines) {
    if (contains(l, needle)) return true;
  }
  return false;
}

// Builds a glTF model in memory: one buffer, views and accessors appended as data is added.
class Builder {
 public:
  Builder() {
    model_.asset.version = "2.0";
    model_.buffers.resize(1);
  }
  tinygltf::Model& model() { return model_; }

  int addView(const void* data, size_t size, size_t stride = 0) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = size;
    view.byteStride = stride;
    const auto* bytes = static_cast<const uint8_t*>(data);
    buf.insert(buf.end(), bytes, bytes + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }
  int addAccessor(int view, size_t offset, int component_type, int type, size_t count,
                  bool normalized = false) {
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.byteOffset = offset;
    acc.componentType = component_type;
    acc.type = type;
    acc.count = count;
    acc.normalized = normalized;
    model_.accessors.push_back(acc);
    return static_cast<int>(model_.accessors.size() - 1);
  }
  // A tightly packed array as a new bufferView + accessor.
  template <typename T>
  int add(const std::vector<T>& values, int component_type, int type, bool normalized = false) {
    const int comps = type == kScalar ? 1 : type;  // VECn == n in tinygltf
    const int view = addView(values.data(), values.size() * sizeof(T));
    return addAccessor(view, 0, component_type, type, values.size() / comps, normalized);
  }
  int addMesh(std::vector<tinygltf::Primitive> prims) {
    tinygltf::Mesh mesh;
    mesh.name = "mesh" + std::to_string(model_.meshes.size());
    mesh.primitives = std::move(prims);
    model_.meshes.push_back(mesh);
    return static_cast<int>(model_.meshes.size() - 1);
  }
  int addNode(int mesh, std::vector<int> children = {}) {
    tinygltf::Node node;
    node.mesh = mesh;
    node.children = std::move(children);
    model_.nodes.push_back(node);
    return static_cast<int>(model_.nodes.size() - 1);
  }
  void setScene(std::vector<int> roots) {
    model_.scenes.resize(1);
    model_.scenes[0].nodes = std::move(roots);
    model_.defaultScene = 0;
  }
  // Writes the file; embedded buffers and images unless told otherwise.
  std::string write(const std::string& name, bool binary = false, bool embed_buffers = true) {
    const std::string path = tempPath(name);
    tinygltf::TinyGLTF writer;
    EXPECT_TRUE(writer.WriteGltfSceneToFile(&model_, path, /*embedImages=*/true, embed_buffers,
                                            /*prettyPrint=*/true, binary))
        << path;
    return path;
  }

 private:
  tinygltf::Model model_;
};

tinygltf::Primitive primitive(int position, int indices = -1,
                              int mode = TINYGLTF_MODE_TRIANGLES) {
  tinygltf::Primitive p;
  p.attributes["POSITION"] = position;
  p.indices = indices;
  p.mode = mode;
  return p;
}

// Unit quad in z = 0, counter-clockwise seen from +z.
const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<uint32_t> kQuadIndices = {0, 1, 2, 0, 2, 3};

// One quad primitive in one node in one scene.
Builder quadBuilder(std::function<void(Builder&, tinygltf::Primitive&)> extra = nullptr) {
  Builder b;
  const int position = b.add(kQuad, kF32, kVec3);  // accessor 0, bufferView 0
  const int indices = b.add(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, kU16, kScalar);  // 1, 1
  tinygltf::Primitive p = primitive(position, indices);
  if (extra) extra(b, p);
  b.addMesh({p});
  b.setScene({b.addNode(0)});
  return b;
}

Status load(const std::string& path, Scene* scene, std::vector<std::string>* warnings = nullptr,
            GltfLoadOptions options = {}) {
  return loadGltf(path, options, scene, warnings);
}

// Loads a file that must fail; checks the message names the file and every given cause, and
// that the output scene was emptied.
void expectFailure(const std::string& path, const std::vector<std::string>& causes) {
  Scene scene;
  scene.meshes.resize(3);  // must be cleared
  scene.instances.resize(2);
  const Status s = load(path, &scene);
  ASSERT_FALSE(s.ok()) << path;
  EXPECT_TRUE(contains(s.error, fs::path(path).filename().string())) << s.error;
  for (const auto& cause : causes) EXPECT_TRUE(contains(s.error, cause)) << s.error;
  EXPECT_TRUE(scene.meshes.empty());
  EXPECT_TRUE(scene.instances.empty());
  EXPECT_TRUE(scene.materials.empty());
  EXPECT_TRUE(scene.textures.empty());
}

void rewriteJson(const std::string& path, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j;
  {
    std::ifstream in(path);
    in >> j;
  }
  edit(j);
  std::ofstream(path) << j.dump(1);
}

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

float crossZ(const Primitive& p, size_t tri) {
  const glm::vec3 a = p.positions[p.indices[3 * tri]];
  const glm::vec3 b = p.positions[p.indices[3 * tri + 1]];
  const glm::vec3 c = p.positions[p.indices[3 * tri + 2]];
  return glm::cross(b - a, c - a).z;
}

// ---------------------------------------------------------------------------------------------
// Indices and attributes

TEST(GltfLoader, IndexTypes) {
  struct Case {
    const char* name;
    int type;
  } cases[] = {{"none", -1}, {"u8", kU8}, {"u16", kU16}, {"u32", kU32}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Builder b;
    int indices = -1;
    std::vector<float> positions = kQuad;
    if (c.type == kU8) {
      indices = b.add(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, kU8, kScalar);
    } else if (c.type == kU16) {
      indices = b.add(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, kU16, kScalar);
    } else if (c.type == kU32) {
      indices = b.add(kQuadIndices, kU32, kScalar);
    } else {
      positions.clear();  // unrolled: 6 vertices
      for (uint32_t i : kQuadIndices) {
        positions.insert(positions.end(), kQuad.begin() + 3 * i, kQuad.begin() + 3 * i + 3);
      }
    }
    b.addMesh({primitive(b.add(positions, kF32, kVec3), indices)});
    b.setScene({b.addNode(0)});
    Scene scene;
    const Status s = load(b.write(std::string("index_") + c.name + ".gltf"), &scene);
    ASSERT_TRUE(s.ok()) << s.error;
    ASSERT_EQ(scene.meshes.size(), 1u);
    ASSERT_EQ(scene.meshes[0].primitives.size(), 1u);
    const Primitive& p = scene.meshes[0].primitives[0];
    if (c.type == -1) {
      EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
      EXPECT_EQ(p.positions.size(), 6u);
    } else {
      EXPECT_EQ(p.indices, kQuadIndices);
      ASSERT_EQ(p.positions.size(), 4u);
      EXPECT_EQ(p.positions[2], glm::vec3(1, 1, 0));
    }
    EXPECT_EQ(p.material, -1);
    ASSERT_EQ(p.normals.size(), p.positions.size());  // generated
    for (const auto& n : p.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  }
}

TEST(GltfLoader, AttributeTypes) {
  Builder b = quadBuilder([](Builder& b, tinygltf::Primitive& p) {
    p.attributes["NORMAL"] = b.add(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, kF32, kVec3);
    p.attributes["TANGENT"] =
        b.add(std::vector<float>{1, 0, 0, 1, 1, 0, 0, -1, 1, 0, 0, 1, 1, 0, 0, 1}, kF32, kVec4);
    p.attributes["TEXCOORD_0"] = b.add(std::vector<uint8_t>{0, 0, 255, 0, 255, 255, 128, 1}, kU8, kVec2, true);
    p.attributes["TEXCOORD_1"] =
        b.add(std::vector<uint16_t>{0, 0, 65535, 0, 65535, 65535, 32768, 1}, kU16, kVec2, true);
    // COLOR_0 as VEC3 float: alpha becomes 1.
    p.attributes["COLOR_0"] = b.add(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5f, 0.5f, 0.5f}, kF32, kVec3);
  });
  Scene scene;
  Status s = load(b.write("attributes.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  const Primitive& p = scene.meshes[0].primitives[0];
  ASSERT_EQ(p.normals.size(), 4u);
  EXPECT_EQ(p.normals[3], glm::vec3(0, 0, 1));
  ASSERT_EQ(p.tangents.size(), 4u);
  EXPECT_EQ(p.tangents[1], glm::vec4(1, 0, 0, -1));
  ASSERT_EQ(p.uv0.size(), 4u);
  EXPECT_EQ(p.uv0[1], glm::vec2(1, 0));
  EXPECT_EQ(p.uv0[3], glm::vec2(128 / 255.0f, 1 / 255.0f));
  ASSERT_EQ(p.uv1.size(), 4u);
  EXPECT_EQ(p.uv1[2], glm::vec2(1, 1));
  EXPECT_EQ(p.uv1[3], glm::vec2(32768 / 65535.0f, 1 / 65535.0f));
  ASSERT_EQ(p.colors.size(), 4u);
  EXPECT_EQ(p.colors[0], glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(p.colors[3], glm::vec4(0.5f, 0.5f, 0.5f, 1));

  // COLOR_0 VEC4 as normalized u8 and u16.
  for (int type : {kU8, kU16}) {
    SCOPED_TRACE(type);
    Builder c = quadBuilder([type](Builder& b, tinygltf::Primitive& p) {
      if (type == kU8) {
        p.attributes["COLOR_0"] = b.add(
            std::vector<uint8_t>{255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 0, 51, 102, 153, 204}, kU8, kVec4, true);
      } else {
        p.attributes["COLOR_0"] = b.add(std::vector<uint16_t>{65535, 0, 0, 65535, 0, 65535, 0, 32768, 0, 0,
                                                              65535, 0, 13107, 26214, 39321, 52428},
                                        kU16, kVec4, true);
      }
    });
    Scene sc;
    s = load(c.write("colors_" + std::to_string(type) + ".glb", /*binary=*/true), &sc);
    ASSERT_TRUE(s.ok()) << s.error;
    const Primitive& q = sc.meshes[0].primitives[0];
    ASSERT_EQ(q.colors.size(), 4u);
    EXPECT_EQ(q.colors[0], glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(q.colors[2], glm::vec4(0, 0, 1, 0));
    if (type == kU8) {
      EXPECT_EQ(q.colors[1], glm::vec4(0, 1, 0, 128 / 255.0f));
      EXPECT_EQ(q.colors[3], glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));  // 51/255 etc. round to these
    } else {
      EXPECT_EQ(q.colors[1], glm::vec4(0, 1, 0, 32768 / 65535.0f));
      EXPECT_EQ(q.colors[3], glm::vec4(13107 / 65535.0f, 26214 / 65535.0f, 39321 / 65535.0f, 52428 / 65535.0f));
    }
  }
}

TEST(GltfLoader, InterleavedByteStride) {
  // One bufferView, 32-byte vertices: position (12), normal (12), uv (8).
  struct Vertex {
    float p[3], n[3], uv[2];
  };
  static_assert(sizeof(Vertex) == 32, "packed");
  std::vector<Vertex> vertices;
  for (int i = 0; i < 4; ++i) {
    Vertex v{};
    for (int c = 0; c < 3; ++c) v.p[c] = kQuad[3 * i + c];
    v.n[0] = 0.0f; v.n[1] = 0.0f; v.n[2] = 1.0f;
    v.uv[0] = kQuad[3 * i] * 0.5f;
    v.uv[1] = static_cast<float>(i);
    vertices.push_back(v);
  }
  Builder b;
  const int view = b.addView(vertices.data(), vertices.size() * sizeof(Vertex), sizeof(Vertex));
  tinygltf::Primitive p = primitive(b.addAccessor(view, 0, kF32, kVec3, 4),
                                    b.add(kQuadIndices, kU32, kScalar));
  p.attributes["NORMAL"] = b.addAccessor(view, 12, kF32, kVec3, 4);
  p.attributes["TEXCOORD_0"] = b.addAccessor(view, 24, kF32, kVec2, 4);
  b.addMesh({p});
  b.setScene({b.addNode(0)});
  for (bool binary : {false, true}) {
    Scene scene;
    const Status s = load(b.write(binary ? "interleaved.glb" : "interleaved.gltf", binary), &scene);
    ASSERT_TRUE(s.ok()) << s.error;
    const Primitive& q = scene.meshes[0].primitives[0];
    ASSERT_EQ(q.positions.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(q.positions[i], glm::vec3(kQuad[3 * i], kQuad[3 * i + 1], kQuad[3 * i + 2]));
      EXPECT_EQ(q.normals[i], glm::vec3(0, 0, 1));
      EXPECT_EQ(q.uv0[i], glm::vec2(kQuad[3 * i] * 0.5f, static_cast<float>(i)));
    }
  }
}

TEST(GltfLoader, SparseAccessor) {
  Builder b;
  const int pos = b.add(kQuad, kF32, kVec3);
  const int idx_view = b.addView(std::vector<uint8_t>{2, 0, 0, 0}.data(), 4);  // padded
  const std::vector<float> replacement = {5, 6, 7};
  const int val_view = b.addView(replacement.data(), 12);
  auto& acc = b.model().accessors[pos];
  acc.sparse.isSparse = true;
  acc.sparse.count = 1;
  acc.sparse.indices.bufferView = idx_view;
  acc.sparse.indices.byteOffset = 0;
  acc.sparse.indices.componentType = kU8;
  acc.sparse.values.bufferView = val_view;
  acc.sparse.values.byteOffset = 0;
  b.addMesh({primitive(pos, b.add(kQuadIndices, kU32, kScalar))});
  b.setScene({b.addNode(0)});
  Scene scene;
  const Status s = load(b.write("sparse.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  const Primitive& p = scene.meshes[0].primitives[0];
  EXPECT_EQ(p.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(p.positions[2], glm::vec3(5, 6, 7));
}

// ---------------------------------------------------------------------------------------------
// Modes

TEST(GltfLoader, TriangleStripAndFan) {
  // Strip zig-zag: every triangle counter-clockwise once odd ones are flipped.
  const std::vector<float> strip = {0, 1, 0, 0, 0, 0, 1, 1, 0, 1, 0, 0, 2, 1, 0, 2, 0, 0};
  const std::vector<float> fan = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0};
  Builder b;
  tinygltf::Primitive ps = primitive(b.add(strip, kF32, kVec3), -1, TINYGLTF_MODE_TRIANGLE_STRIP);
  // The same strip through an index buffer.
  const int strip_pos = b.add(strip, kF32, kVec3);
  const int strip_idx = b.add(std::vector<uint16_t>{0, 1, 2, 3, 4, 5}, kU16, kScalar);
  tinygltf::Primitive pi = primitive(strip_pos, strip_idx, TINYGLTF_MODE_TRIANGLE_STRIP);
  tinygltf::Primitive pf = primitive(b.add(fan, kF32, kVec3), -1, TINYGLTF_MODE_TRIANGLE_FAN);
  b.addMesh({ps, pi, pf});
  b.setScene({b.addNode(0)});
  Scene scene;
  const Status s = load(b.write("strip_fan.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  const auto& prims = scene.meshes[0].primitives;
  ASSERT_EQ(prims.size(), 3u);
  for (int k = 0; k < 2; ++k) {
    const Primitive& p = prims[k];
    ASSERT_EQ(p.indices.size(), 12u);  // 6 vertices -> 4 triangles
    EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5}));
    for (size_t t = 0; t < 4; ++t) EXPECT_GT(crossZ(p, t), 0.0f) << t;
  }
  const Primitive& f = prims[2];
  EXPECT_EQ(f.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  for (size_t t = 0; t < 3; ++t) EXPECT_GT(crossZ(f, t), 0.0f) << t;
}

TEST(GltfLoader, PointsAndLinesAreSkippedWithWarning) {
  Builder b;
  const int pos = b.add(kQuad, kF32, kVec3);
  b.addMesh({primitive(pos, -1, TINYGLTF_MODE_POINTS), primitive(pos, b.add(kQuadIndices, kU32, kScalar)),
             primitive(pos, -1, TINYGLTF_MODE_LINE_STRIP)});
  b.model().meshes[0].name = "Mixed";
  b.setScene({b.addNode(0)});
  Scene scene;
  std::vector<std::string> warnings;
  const Status s = load(b.write("points.gltf"), &scene, &warnings);
  ASSERT_TRUE(s.ok()) << s.error;
  ASSERT_EQ(scene.meshes[0].primitives.size(), 1u);
  EXPECT_EQ(scene.meshes[0].primitives[0].indices, kQuadIndices);
  EXPECT_TRUE(anyContains(warnings, "mesh 0 (\"Mixed\") primitive 0 has mode POINTS"));
  EXPECT_TRUE(anyContains(warnings, "primitive 2 has mode LINE_STRIP"));
}

// ---------------------------------------------------------------------------------------------
// Nodes

TEST(GltfLoader, NodeTransforms) {
  Builder b = quadBuilder();
  auto& nodes = b.model().nodes;
  nodes[0].matrix = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1};
  const int trs = b.addNode(0);
  b.model().nodes[trs].translation = {1, 2, 3};
  b.model().nodes[trs].rotation = {0, 0, 0, 1};
  b.model().nodes[trs].scale = {2, 3, 4};
  const int rot = b.addNode(0);
  b.model().nodes[rot].rotation = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};  // 90 deg about z
  // parent (translate 10) -> child (scale 2, no mesh) -> grandchild (matrix translate y 1)
  const int grandchild = b.addNode(0);
  b.model().nodes[grandchild].matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1};
  const int child = b.addNode(-1, {grandchild});
  b.model().nodes[child].scale = {2, 2, 2};
  const int parent = b.addNode(0, {child});
  b.model().nodes[parent].translation = {10, 0, 0};
  b.setScene({0, trs, rot, parent});

  Scene scene;
  const Status s = load(b.write("nodes.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 5u);  // pre-order: 0, trs, rot, parent, grandchild
  const glm::mat4 m0(glm::vec4(2, 0, 0, 0), glm::vec4(0, 2, 0, 0), glm::vec4(0, 0, 2, 0),
                     glm::vec4(1, 2, 3, 1));
  EXPECT_EQ(scene.instances[0].world, m0);
  const glm::mat4 m1(glm::vec4(2, 0, 0, 0), glm::vec4(0, 3, 0, 0), glm::vec4(0, 0, 4, 0),
                     glm::vec4(1, 2, 3, 1));
  EXPECT_EQ(scene.instances[1].world, m1);
  const glm::mat4& r = scene.instances[2].world;
  const glm::mat4 rz(glm::vec4(0, 1, 0, 0), glm::vec4(-1, 0, 0, 0), glm::vec4(0, 0, 1, 0),
                     glm::vec4(0, 0, 0, 1));
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(r[c][k], rz[c][k], 1e-7) << c << k;
  EXPECT_EQ(scene.instances[3].world, glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0),
                                                glm::vec4(0, 0, 1, 0), glm::vec4(10, 0, 0, 1)));
  const glm::mat4 nested(glm::vec4(2, 0, 0, 0), glm::vec4(0, 2, 0, 0), glm::vec4(0, 0, 2, 0),
                         glm::vec4(10, 2, 0, 1));
  EXPECT_EQ(scene.instances[4].world, nested);
  for (const Instance& inst : scene.instances) EXPECT_EQ(inst.mesh, 0);
  // World position of vertex 2 (1, 1, 0) of the nested instance: (12, 4, 0).
  const glm::vec4 w = scene.instances[4].world * glm::vec4(scene.meshes[0].primitives[0].positions[2], 1.0f);
  EXPECT_EQ(w, glm::vec4(12, 4, 0, 1));
  glm::vec3 lo, hi;
  ASSERT_TRUE(sceneBounds(scene, &lo, &hi));
  // The rotated quad reaches x = -1; the TRS node y = 2 + 3 = 5; the nested one x = 12.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(lo[c], glm::vec3(-1, 0, 0)[c], 1e-6f);
    EXPECT_NEAR(hi[c], glm::vec3(12, 5, 3)[c], 1e-6f);
  }
}

TEST(GltfLoader, MeshReusedByTwoNodes) {
  Builder b = quadBuilder();
  const int second = b.addNode(0);
  b.model().nodes[second].translation = {0, 0, -5};
  b.setScene({0, second});
  Scene scene;
  const Status s = load(b.write("reuse.glb", true), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  EXPECT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_EQ(scene.instances[0].mesh, 0);
  EXPECT_EQ(scene.instances[1].mesh, 0);
  EXPECT_EQ(scene.instances[1].world[3], glm::vec4(0, 0, -5, 1));
}

TEST(GltfLoader, SceneSelection) {
  Builder b;
  const int pos = b.add(kQuad, kF32, kVec3);
  const int idx = b.add(kQuadIndices, kU32, kScalar);
  b.addMesh({primitive(pos, idx)});
  b.addMesh({primitive(pos, idx)});
  b.addNode(0);
  b.addNode(1);
  b.model().scenes.resize(2);
  b.model().scenes[0].nodes = {0};
  b.model().scenes[1].nodes = {1, 0};
  b.model().defaultScene = 1;
  Scene scene;
  Status s = load(b.write("scenes.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_EQ(scene.meshes.size(), 2u);
  // No scene at all: every root node.
  b.model().scenes.clear();
  b.model().defaultScene = -1;
  b.model().nodes[0].children = {1};
  s = load(b.write("noscene.gltf"), &scene);
  ASSERT_TRUE(s.ok()) << s.error;
  EXPECT_EQ(scene.instances.size(), 2u);
}

// ---------------------------------------------------------------------------------------------
// Normals

// Unit cube [0,1]^3 without normals, 8 vertices. Each face is split along the diagonal that
// joins its two even-parity corners, so every vertex sees the same number of triangles on
// each of its faces: the area-weighted smooth normal then points exactly along the diagonal.
Primitive cube() {
  Primitive p;
  for (int i = 0; i < 8; ++i) p.positions.push_back(glm::vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::vector<uint32_t> quad;
      const int corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (const auto& c : corners) {
        int coord[3];
        coord[axis] = side;
        coord[u] = c[0];
        coord[v] = c[1];
        quad.push_back(static_cast<uint32_t>(coord[0] + 2 * coord[1] + 4 * coord[2]));
      }
      glm::vec3 outward(0.0f);
      outward[axis] = side ? 1.0f : -1.0f;
      const glm::vec3 n = glm::cross(p.positions[quad[1]] - p.positions[quad[0]],
                                     p.positions[quad[2]] - p.positions[quad[0]]);
      if (glm::dot(n, outward) < 0) std::reverse(quad.begin(), quad.end());
      const auto parity = [&](uint32_t i) { return ((i & 1) + ((i >> 1) & 1) + ((i >> 2) & 1)) % 2; };
      while (parity(quad[0]) != 0) std::rotate(quad.begin(), quad.begin() + 1, quad.end());
      for (uint32_t k : {0, 1, 2, 0, 2, 3}) p.indices.push_back(quad[k]);
    }
  }
  return p;
}

void expectHardCube(const Primitive& p) {
  ASSERT_EQ(p.positions.size(), 24u);
  ASSERT_EQ(p.normals.size(), 24u);
  ASSERT_EQ(p.indices.size(), 36u);
  for (size_t t = 0; t < 12; ++t) {
    const glm::vec3 a = p.positions[p.indices[3 * t]], b = p.positions[p.indices[3 * t + 1]],
                    c = p.positions[p.indices[3 * t + 2]];
    const glm::vec3 face = glm::normalize(glm::cross(b - a, c - a));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(p.normals[p.indices[3 * t + k]], face) << t << " " << k;
    EXPECT_EQ(std::fabs(face.x) + std::fabs(face.y) + std::fabs(face.z), 1.0f);  // axis-aligned
  }
  std::set<std::pair<uint32_t, uint32_t>> seen;  // every position x normal once
  for (size_t i = 0; i < 24; ++i) {
    const glm::vec3 q = p.positions[i];
    const uint32_t pi = uint32_t(q.x) + 2 * uint32_t(q.y) + 4 * uint32_t(q.z);
    const glm::vec3 n = p.normals[i];
    const uint32_t ni = n.x != 0 ? 0 : (n.y != 0 ? 1 : 2);
    EXPECT_TRUE(seen.insert({pi, ni}).second);
  }
}

void expectSmoothCube(const Primitive& p) {
  ASSERT_EQ(p.positions.size(), 8u);
  ASSERT_EQ(p.normals.size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    const glm::vec3 d = glm::normalize(p.positions[i] - glm::vec3(0.5f));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.normals[i][c], d[c], 1e-6f) << i;
  }
}

TEST(GenerateNormals, CubeCrease) {
  Primitive hard = cube();
  hard.uv0.assign(8, glm::vec2(0.25f));
  hard.colors.resize(8);
  for (int i = 0; i < 8; ++i) hard.colors[i] = glm::vec4(float(i));
  generateNormals(hard, 60.0f);
  expectHardCube(hard);
  ASSERT_EQ(hard.uv0.size(), 24u);
  ASSERT_EQ(hard.colors.size(), 24u);
  for (size_t i = 0; i < 24; ++i) {  // copies carry their vertex's attributes
    const glm::vec3 q = hard.positions[i];
    EXPECT_EQ(hard.colors[i].x, q.x + 2 * q.y + 4 * q.z);
    EXPECT_EQ(hard.uv0[i], glm::vec2(0.25f));
  }
  Primitive smooth = cube();
  generateNormals(smooth, 180.0f);
  expectSmoothCube(smooth);
  EXPECT_EQ(smooth.indices, cube().indices);
  // 89 degrees still splits a cube; 91 degrees merges everything (no split needed).
  Primitive p89 = cube();
  generateNormals(p89, 89.0f);
  EXPECT_EQ(p89.positions.size(), 24u);
  Primitive p91 = cube();
  generateNormals(p91, 91.0f);
  EXPECT_EQ(p91.positions.size(), 8u);
}

TEST(GenerateNormals, CubeThroughLoader) {
  const Primitive c = cube();
  std::vector<float> pos;
  for (const auto& q : c.positions) pos.insert(pos.end(), {q.x, q.y, q.z});
  Builder b;
  b.addMesh({primitive(b.add(pos, kF32, kVec3), b.add(c.indices, kU32, kScalar))});
  b.setScene({b.addNode(0)});
  const std::string path = b.write("cube.gltf");
  Scene scene;
  GltfLoadOptions opt;
  opt.crease_degrees = 60.0f;
  Status s = load(path, &scene, nullptr, opt);
  ASSERT_TRUE(s.ok()) << s.error;
  expectHardCube(scene.meshes[0].primitives[0]);
  opt.crease_degrees = 180.0f;
  s = load(path, &scene, nullptr, opt);
  ASSERT_TRUE(s.ok()) << s.error;
  expectSmoothCube(scene.meshes[0].primitives[0]);
}

TEST(GenerateNormals, DegenerateAndIsolated) {
  Primitive p;
  p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {2, 0, 0}};
  // a real triangle, a zero-area one (collinear), one with a repeated index
  p.indices = {0, 1, 2, 0, 1, 4, 3, 3, 0};
  generateNormals(p, 60.0f);
  ASSERT_EQ(p.normals.size(), 5u);  // no split: the degenerate faces add nothing
  EXPECT_EQ(p.normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.normals[2], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.normals[3], glm::vec3(0, 0, 1));  // only in degenerate faces: the fallback
  EXPECT_EQ(p.normals[4], glm::vec3(0, 0, 1));
  EXPECT_EQ(p.indices, (std::vector<uint32_t>{0, 1, 2, 0, 1, 4, 3, 3, 0}));
  Primitive empty;
  generateNormals(empty, 60.0f);
  EXPECT_TRUE(empty.normals.empty());
}

TEST(GenerateNormals, AreaWeighted) {
  // Two faces sharing vertex 0 at 45 degrees, one four times the area of the other.
  Primitive p;
  p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {0, 0, 4}};
  p.indices = {0, 1, 2, 0, 4, 3};  // normals +z (area 0.5) and +y (area 4)
  generateNormals(p, 180.0f);
  const glm::vec3 expect = glm::normalize(glm::vec3(0, 8, 1));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.normals[0][c], expect[c], 1e-6f);
}

TEST(GenerateNormals, LargeMeshIsFast) {
  // 200k-triangle grid fan-heavy mesh: must finish quickly (O(n)).
  const int n = 317;
  Primitive p;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      p.positions.push_back(glm::vec3(x, y, std::sin(x * 0.3f) * std::cos(y * 0.2f) * 3.0f));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t i = y * (n + 1) + x;
      for (uint32_t k : {i, i + 1, i + n + 2, i, i + n + 2, i + n + 1}) p.indices.push_back(k);
    }
  // plus a 100k-triangle planar fan around one centre vertex
  const uint32_t centre = static_cast<uint32_t>(p.positions.size());
  p.positions.push_back(glm::vec3(0, 0, -10));
  const int fan = 100000;
  for (int i = 0; i <= fan; ++i) {
    const float a = 6.2831853f * i / fan;
    p.positions.push_back(glm::vec3(std::cos(a), std::sin(a), -10));
  }
  for (int i = 0; i < fan; ++i) p.indices.insert(p.indices.end(), {centre, centre + 1 + i, centre + 2 + i});
  const auto t0 = std::chrono::steady_clock::now();
  generateNormals(p, 60.0f);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(ms, 2000.0);
  EXPECT_EQ(p.normals[centre], glm::vec3(0, 0, 1));
  std::printf("generateNormals: %zu triangles in %.1f ms\n", p.indices.size() / 3, ms);
}

// ---------------------------------------------------------------------------------------------
// Generated texture coordinates

// A closed ring of `segments` quads around the y axis (radius 1, y in [-1, 1]), with a pole
// vertex above and below joined by fans: the cylinder's and sphere's seam and poles.
Primitive ringWithPoles(int segments) {
  Primitive p;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / segments;
    for (float y : {-1.0f, 1.0f}) p.positions.push_back(glm::vec3(float(std::sin(a)), y, float(std::cos(a))));
  }
  const uint32_t top = uint32_t(p.positions.size()), bottom = top + 1;
  p.positions.push_back(glm::vec3(0, 2, 0));
  p.positions.push_back(glm::vec3(0, -2, 0));
  for (int i = 0; i < segments; ++i) {
    const uint32_t a = 2 * i, b = 2 * ((i + 1) % segments);  // bottom rim vertices; +1: top
    for (uint32_t k : {a, b, b + 1, a, b + 1, a + 1, a + 1, b + 1, top, b, a, bottom}) p.indices.push_back(k);
  }
  return p;
}

TEST(GenerateUvs, PlanarIsTheFittedSquare) {
  Primitive p;
  p.positions = {{2, 1, 0}, {6, 1, 5}, {6, 3, -5}, {2, 3, 1}};
  p.indices = {0, 1, 2, 0, 2, 3};
  generateUvs(p, UvMapping::kPlanar, uvMapFitting(p, UvMapping::kPlanar), 0);
  ASSERT_EQ(p.uv0.size(), 4u);  // no seam: nothing copied
  EXPECT_EQ(p.uv0[0], glm::vec2(0, 1));  // x low, y low: the image's bottom left
  EXPECT_EQ(p.uv0[1], glm::vec2(1, 1));
  EXPECT_EQ(p.uv0[2], glm::vec2(1, 0));
  EXPECT_EQ(p.uv0[3], glm::vec2(0, 0));
}

TEST(GenerateUvs, AnglesMatchTheirClosedForm) {
  // Points around the y axis at known angles and heights: u = atan2(x, z) / 2pi + 1/2 and,
  // spherical, v = polar angle / pi, to float precision.
  Primitive p;
  std::vector<double> az, polar;
  for (int i = 0; i < 97; ++i) {
    const double a = -3.1 + 6.2 * i / 96.0, t = 0.02 + 3.1 * i / 96.0;
    az.push_back(a);
    polar.push_back(t);
    p.positions.push_back(glm::vec3(float(std::sin(t) * std::sin(a)), float(std::cos(t)), float(std::sin(t) * std::cos(a))));
  }
  for (UvMapping m : {UvMapping::kCylindrical, UvMapping::kSpherical}) {
    Primitive q = p;  // no triangles: each vertex's own uv
    generateUvs(q, m, glm::mat4(1.0f), 1);
    ASSERT_EQ(q.uv1.size(), p.positions.size());
    for (size_t i = 0; i < az.size(); ++i) {
      const glm::dvec3 v(p.positions[i]);
      EXPECT_NEAR(q.uv1[i].x, std::atan2(v.x, v.z) / (2 * 3.14159265358979323846) + 0.5, 2e-7) << i;
      const double want_v = m == UvMapping::kCylindrical ? (1.0 - v.y) / 2
                                                         : std::atan2(std::hypot(v.x, v.z), v.y) / 3.14159265358979323846;
      EXPECT_NEAR(q.uv1[i].y, want_v, 2e-7) << i;
    }
    EXPECT_TRUE(q.uv0.empty());
  }
}

TEST(GenerateUvs, SeamAndPolesStayOutOfTheTriangles) {
  const int segments = 24;
  const Primitive ring = ringWithPoles(segments);
  for (UvMapping m : {UvMapping::kCylindrical, UvMapping::kSpherical}) {
    Primitive p = ring;
    p.normals.assign(p.positions.size(), glm::vec3(0, 1, 0));
    generateUvs(p, m, glm::mat4(1.0f), 0);
    ASSERT_EQ(p.uv0.size(), p.positions.size());
    ASSERT_EQ(p.normals.size(), p.positions.size());
    ASSERT_EQ(p.indices.size(), ring.indices.size());
    for (size_t c = 0; c < p.indices.size(); ++c)  // the same corners, perhaps other copies
      ASSERT_EQ(p.positions[p.indices[c]], ring.positions[ring.indices[c]]) << c;
    double widest = 0;
    for (size_t f = 0; f < p.indices.size(); f += 3) {
      float lo = 9, hi = -9;
      for (int k = 0; k < 3; ++k) lo = std::min(lo, p.uv0[p.indices[f + k]].x), hi = std::max(hi, p.uv0[p.indices[f + k]].x);
      widest = std::max(widest, double(hi - lo));
    }
    // Each triangle spans one segment (plus a pole's mean, within it).
    EXPECT_LE(widest, 1.0 / segments + 1e-6);
    // The seam's rim vertices (u = 0 there) and the poles (one per fan triangle) were copied.
    EXPECT_EQ(p.positions.size(), ring.positions.size() + 2 + 2 * (segments - 1));
  }
}


// ---------------------------------------------------------------------------------------------
// Bounds

TEST(SceneBounds, Instances) {
  Scene scene;
  glm::vec3 lo, hi;
  EXPECT_FALSE(sceneBounds(scene, &lo, &hi));
  Mesh mesh;
  Primitive p;
  p.positions = {{0, 0, 0}, {1, 2, 3}, {-1, 0, 0}};
  p.indices = {0, 1, 2};
  mesh.primitives.push_back(p);
  scene.meshes.push_back(mesh);
  EXPECT_FALSE(sceneBounds(scene, &lo, &hi));  // a mesh nobody draws
  Instance a;
  a.mesh = 0;
  scene.instances.push_back(a);
  Instance b;
  b.mesh = 0;
  b.world = glm::mat4(glm::vec4(2, 0, 0, 0), glm::vec4(0, 2, 0, 0), glm::vec4(0, 0, 2, 0),
                      glm::vec4(10, 0, 0, 1));
  scene.instances.push_back(b);
  ASSERT_TRUE(sceneBounds(scene, &lo, &hi));
  EXPECT_EQ(lo, glm::vec3(-1, 0, 0));
  EXPECT_EQ(hi, glm::vec3(12, 4, 6));
}

// ---------------------------------------------------------------------------------------------
// Materials and textures

tinygltf::Image image(int w, int h, int components, uint8_t seed) {
  tinygltf::Image img;
  img.width = w;
  img.height = h;
  img.component = components;
  img.bits = 8;
  img.pixel_type = kU8;
  img.mimeType = "image/png";
  for (int i = 0; i < w * h * components; ++i) img.image.push_back(static_cast<uint8_t>(seed + 17 * i));
  return img;
}

// The quad with both uv sets and material 0.
Builder texturedQuadBuilder() {
  return quadBuilder([](Builder& b, tinygltf::Primitive& p) {
    p.attributes["TEXCOORD_0"] = b.add(std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}, kF32, kVec2);
    p.attributes["TEXCOORD_1"] = b.add(std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}, kF32, kVec2);
    p.material = 0;
  });
}

TEST(GltfLoader, MaterialsTexturesSamplers) {
  Builder b = texturedQuadBuilder();
  auto& m = b.model();
  m.images.push_back(image(2, 2, 4, 10));  // 0: base colour of material 0, normal of material 1
  m.images.push_back(image(3, 1, 1, 50));  // 1: grey, normal map of material 0
  m.images.push_back(image(2, 2, 3, 90));  // 2: used by nobody
  m.images[0].name = "rgba";
  tinygltf::Sampler s0;
  s0.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  s0.wrapT = TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
  s0.magFilter = TINYGLTF_TEXTURE_FILTER_NEAREST;
  s0.minFilter = TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR;
  tinygltf::Sampler s1;
  s1.wrapS = 1234;  // invalid: REPEAT with a warning
  s1.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  s1.magFilter = 42;
  m.samplers = {s0, s1};
  tinygltf::Texture t0, t1, t2;
  t0.source = 0;
  t0.sampler = 0;
  t1.source = 1;  // no sampler: defaults
  t2.source = 0;
  t2.sampler = 1;
  m.textures = {t0, t1, t2};
  tinygltf::Material m0;
  m0.name = "first";
  m0.pbrMetallicRoughness.baseColorFactor = {0.5, 0.25, 1.0, 0.75};
  m0.pbrMetallicRoughness.baseColorTexture.index = 0;
  m0.pbrMetallicRoughness.baseColorTexture.texCoord = 1;
  m0.normalTexture.index = 1;
  m0.normalTexture.scale = 0.5;
  m0.doubleSided = true;
  m0.alphaMode = "MASK";
  m0.alphaCutoff = 0.25;
  tinygltf::Material m1;
  m1.normalTexture.index = 2;
  m1.alphaMode = "BLEND";
  tinygltf::Material m2;  // all defaults
  m.materials = {m0, m1, m2};

  Scene scene;
  std::vector<std::string> warnings;
  GltfLoadOptions opt;
  opt.srgb = true;
  const Status s = load(b.write("materials.gltf"), &scene, &warnings, opt);
  ASSERT_TRUE(s.ok()) << s.error;
  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_EQ(scene.meshes[0].primitives[0].material, 0);
  const Material& a = scene.materials[0];
  EXPECT_EQ(a.name, "first");
  EXPECT_EQ(a.base_color, glm::vec4(0.5f, 0.25f, 1.0f, 0.75f));
  EXPECT_TRUE(a.double_sided);
  EXPECT_EQ(a.alpha_mode, AlphaMode::kMask);
  EXPECT_EQ(a.alpha_cutoff, 0.25f);
  EXPECT_EQ(a.normal_scale, 0.5f);
  EXPECT_EQ(a.base_color_texture.texcoord, 1);
  EXPECT_EQ(a.base_color_texture.sampler.wrap_s, Wrap::kClampToEdge);
  EXPECT_EQ(a.base_color_texture.sampler.wrap_t, Wrap::kMirroredRepeat);
  EXPECT_FALSE(a.base_color_texture.sampler.mag_linear);
  EXPECT_FALSE(a.base_color_texture.sampler.min_linear);
  EXPECT_EQ(a.base_color_texture.sampler.mip, MipFilter::kLinear);
  const Sampler defaults;
  EXPECT_EQ(a.normal_texture.sampler.wrap_s, defaults.wrap_s);
  EXPECT_EQ(a.normal_texture.sampler.mip, defaults.mip);
  EXPECT_TRUE(a.normal_texture.sampler.min_linear);
  const Material& bm = scene.materials[1];
  EXPECT_EQ(bm.alpha_mode, AlphaMode::kBlend);
  EXPECT_EQ(bm.normal_texture.sampler.wrap_s, Wrap::kRepeat);
  EXPECT_TRUE(bm.normal_texture.sampler.mag_linear);
  EXPECT_TRUE(bm.normal_texture.sampler.min_linear);
  EXPECT_EQ(bm.normal_texture.sampler.mip, MipFilter::kNone);
  EXPECT_TRUE(anyContains(warnings, "sampler 1 has invalid wrapS 1234"));
  EXPECT_TRUE(anyContains(warnings, "sampler 1 has invalid magFilter 42"));
  const Material& c = scene.materials[2];
  EXPECT_EQ(c.base_color_texture.texture, -1);
  EXPECT_EQ(c.normal_texture.texture, -1);
  EXPECT_EQ(c.alpha_mode, AlphaMode::kOpaque);
  EXPECT_EQ(c.base_color, glm::vec4(1.0f));

  // Image 0 twice (sRGB colour, linear normal map), image 1 once, image 2 not at all.
  ASSERT_EQ(scene.textures.size(), 3u);
  const Texture& base = scene.textures[a.base_color_texture.texture];
  const Texture& normal0 = scene.textures[a.normal_texture.texture];
  const Texture& normal1 = scene.textures[bm.normal_texture.texture];
  EXPECT_TRUE(base.srgb);
  EXPECT_TRUE(base.mips_in_linear_light);
  EXPECT_FALSE(normal0.srgb);
  EXPECT_FALSE(normal1.srgb);
  EXPECT_NE(a.base_color_texture.texture, bm.normal_texture.texture);
  EXPECT_EQ(base.name, "rgba");
  ASSERT_FALSE(base.levels.empty());
  EXPECT_EQ(base.levels[0].width, 2);
  EXPECT_EQ(rowMajor(base.levels[0]), m.images[0].image);
  EXPECT_EQ(rowMajor(normal1.levels[0]), m.images[0].image);
  ASSERT_FALSE(normal0.levels.empty());
  ASSERT_EQ(normal0.levels[0].width, 3);
  ASSERT_EQ(normal0.levels[0].height, 1);
  for (int i = 0; i < 3; ++i) {  // grey -> (g, g, g, 255)
    const uint8_t g = m.images[1].image[i];
    const uint8_t* px = normal0.levels[0].texel(i, 0);
    EXPECT_EQ(px[0], g);
    EXPECT_EQ(px[1], g);
    EXPECT_EQ(px[2], g);
    EXPECT_EQ(px[3], 255);
  }
  // Linear colour mode: sRGB mips averaged as bytes.
  Scene linear;
  opt.srgb = false;
  ASSERT_TRUE(load(tempPath("materials.gltf"), &linear, nullptr, opt).ok());
  EXPECT_FALSE(linear.textures[linear.materials[0].base_color_texture.texture].mips_in_linear_light);
}

TEST(GltfLoader, ShininessFromRoughness) {
  Builder b = texturedQuadBuilder();
  auto& m = b.model();
  m.images.push_back(image(2, 2, 4, 10));
  tinygltf::Texture t;
  t.source = 0;
  m.textures = {t};
  tinygltf::Material rough, plain;
  rough.pbrMetallicRoughness.metallicRoughnessTexture.index = 0;
  rough.pbrMetallicRoughness.metallicRoughnessTexture.texCoord = 1;
  rough.pbrMetallicRoughness.roughnessFactor = 0.5;
  plain.pbrMetallicRoughness.baseColorTexture.index = 0;
  m.materials = {rough, plain};
  const std::string path = b.write("roughness.gltf");
  GltfLoadOptions opt;
  Scene off, on;
  ASSERT_TRUE(load(path, &off, nullptr, opt).ok());
  EXPECT_EQ(off.materials[0].shininess_texture.texture, -1);  // by default the peer's rule
  EXPECT_EQ(off.textures.size(), 1u);
  opt.shininess_from_roughness = true;
  ASSERT_TRUE(load(path, &on, nullptr, opt).ok());
  const Material& a = on.materials[0];
  ASSERT_GE(a.shininess_texture.texture, 0);
  EXPECT_EQ(a.shininess_texture.texcoord, 1);
  EXPECT_EQ(a.shininess_channel, 1);  // roughness is G
  EXPECT_EQ(a.shininess_bias, 1.0f);
  EXPECT_EQ(a.shininess_scale, -0.5f);
  EXPECT_FALSE(on.textures[size_t(a.shininess_texture.texture)].srgb);  // data, not colour
  EXPECT_EQ(on.materials[1].shininess_texture.texture, -1);  // no roughness texture
  // The same image as sRGB colour (material 1) and as linear data (material 0): two textures.
  EXPECT_EQ(on.textures.size(), 2u);
  m.materials[0].pbrMetallicRoughness.metallicRoughnessTexture.index = 3;
  Scene bad;
  const Status st = load(b.write("roughness_bad.gltf"), &bad, nullptr, opt);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.error.find("metallicRoughnessTexture refers to texture 3"), std::string::npos) << st.error;
}

TEST(GltfLoader, WarningsForIgnoredFeatures) {
  Builder b = quadBuilder();
  auto& m = b.model();
  m.cameras.resize(2);
  m.cameras[0].type = "perspective";
  m.cameras[0].perspective.yfov = 1.0;
  m.cameras[0].perspective.znear = 0.1;
  m.cameras[1] = m.cameras[0];
  m.extensionsUsed = {"KHR_materials_unlit"};
  Scene scene;
  std::vector<std::string> warnings;
  const Status s = load(b.write("warnings.gltf"), &scene, &warnings);
  ASSERT_TRUE(s.ok()) << s.error;
  int cameras = 0;
  for (const auto& w : warnings) cameras += contains(w, "camera");
  EXPECT_EQ(cameras, 1);  // one warning per kind
  EXPECT_TRUE(anyContains(warnings, "KHR_materials_unlit"));
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(GltfLoaderErrors, MissingFileNotGltfBadJson) {
  expectFailure(tempPath("does_not_exist.gltf"), {"no such file"});
  const std::string text = tempPath("not_gltf.gltf");
  std::ofstream(text) << "hello, I am not a glTF file\n";
  expectFailure(text, {"not a glTF file"});
  const std::string png = tempPath("fake.glb");
  writeBytes(png, {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13});
  expectFailure(png, {"not a glTF file"});
  const std::string bad = tempPath("bad_json.gltf");
  std::ofstream(bad) << "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [,]}";
  expectFailure(bad, {"invalid JSON"});
  const std::string noasset = tempPath("no_asset.gltf");
  std::ofstream(noasset) << "{\"meshes\": []}";
  expectFailure(noasset, {"asset"});
  const std::string v1 = tempPath("version1.gltf");
  std::ofstream(v1) << "{\"asset\": {\"version\": \"1.0\"}}";
  expectFailure(v1, {"version", "1.0"});
  const std::string array = tempPath("array.gltf");
  std::ofstream(array) << "[1, 2, 3]";
  expectFailure(array, {"not a glTF file"});
}

TEST(GltfLoaderErrors, Truncated) {
  Builder b = quadBuilder();
  // .gltf cut in the middle of its JSON
  const std::string text = b.write("trunc.gltf");
  auto bytes = readBytes(text);
  bytes.resize(bytes.size() / 2);
  writeBytes(text, bytes);
  expectFailure(text, {"invalid JSON"});
  // .glb cut inside its BIN chunk, inside its JSON chunk, inside its header
  const std::string glb = b.write("trunc.glb", true);
  const auto full = readBytes(glb);
  for (size_t keep : {full.size() - 8, size_t(40), size_t(12)}) {
    SCOPED_TRACE(keep);
    writeBytes(glb, std::vector<uint8_t>(full.begin(), full.begin() + keep));
    expectFailure(glb, {"truncated GLB"});
  }
  // .bin shorter than its byteLength
  const std::string ext = b.write("trunc_ext.gltf", false, /*embed_buffers=*/false);
  const std::string bin = tempPath("trunc_ext.bin");
  ASSERT_TRUE(fs::exists(bin));
  auto bin_bytes = readBytes(bin);
  bin_bytes.resize(bin_bytes.size() - 4);
  writeBytes(bin, bin_bytes);
  expectFailure(ext, {"trunc_ext.bin"});
}

TEST(GltfLoaderErrors, MissingBufferFile) {
  Builder b = quadBuilder();
  const std::string path = b.write("missing_bin.gltf", false, /*embed_buffers=*/false);
  ASSERT_TRUE(fs::remove(tempPath("missing_bin.bin")));
  expectFailure(path, {"missing_bin.bin", "not found"});
}

TEST(GltfLoaderErrors, Accessors) {
  {  // accessor index out of range
    Builder b = quadBuilder([](Builder&, tinygltf::Primitive& p) { p.attributes["NORMAL"] = 99; });
    expectFailure(b.write("acc_range.gltf"),
                  {"accessor 99 (NORMAL of mesh 0 primitive 0) does not exist"});
  }
  {  // accessor reads past its bufferView
    Builder b = quadBuilder();
    b.model().accessors[0].count = 5;
    expectFailure(b.write("acc_past.gltf"),
                  {"accessor 0 (POSITION of mesh 0 primitive 0) reads past the end of bufferView 0"});
  }
  {  // byteOffset pushes it past the end
    Builder b = quadBuilder();
    b.model().accessors[1].byteOffset = 4;
    expectFailure(b.write("acc_offset.gltf"),
                  {"accessor 1 (indices of mesh 0 primitive 0) reads past the end of bufferView 1"});
  }
  {  // bufferView outside its buffer
    Builder b = quadBuilder();
    b.model().bufferViews[0].byteLength = 4096;
    expectFailure(b.write("view_past.gltf"), {"bufferView 0", "outside buffer 0"});
  }
  {  // bufferView index out of range
    Builder b = quadBuilder();
    b.model().accessors[0].bufferView = 7;
    expectFailure(b.write("view_range.gltf"), {"accessor 0 (POSITION", "bufferView 7"});
  }
  {  // index value out of range
    Builder b = quadBuilder();
    b.model().buffers[0].data[b.model().bufferViews[1].byteOffset + 4] = 7;  // index 2 := 7
    expectFailure(b.write("index_value.gltf"),
                  {"accessor 1 (indices of mesh 0 primitive 0) holds index 7 at position 2",
                   "4 vertices"});
  }
  {  // wrong component type for POSITION
    Builder b = quadBuilder([](Builder& b, tinygltf::Primitive& p) {
      p.attributes["POSITION"] = b.add(std::vector<uint16_t>(12, 1), kU16, kVec3);
    });
    expectFailure(b.write("pos_type.gltf"), {"POSITION of mesh 0 primitive 0", "VEC3 FLOAT"});
  }
  {  // non-normalized integer texcoords
    Builder b = quadBuilder([](Builder& b, tinygltf::Primitive& p) {
      p.attributes["TEXCOORD_0"] = b.add(std::vector<uint8_t>(8, 1), kU8, kVec2, false);
    });
    expectFailure(b.write("uv_type.gltf"), {"TEXCOORD_0 of mesh 0 primitive 0", "UNSIGNED_BYTE"});
  }
  {  // attribute count mismatch
    Builder b = quadBuilder([](Builder& b, tinygltf::Primitive& p) {
      p.attributes["NORMAL"] = b.add(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, kF32, kVec3);
    });
    expectFailure(b.write("count.gltf"), {"NORMAL of mesh 0 primitive 0", "has 3 elements, but POSITION has 4"});
  }
  {  // no POSITION
    Builder b = quadBuilder([](Builder&, tinygltf::Primitive& p) {
      p.attributes["NORMAL"] = p.attributes["POSITION"];
      p.attributes.erase("POSITION");
    });
    expectFailure(b.write("nopos.gltf"), {"mesh 0 primitive 0 has no POSITION"});
  }
  {  // sparse index out of range
    Builder b = quadBuilder();
    const int idx_view = b.addView(std::vector<uint8_t>{9, 0, 0, 0}.data(), 4);
    const std::vector<float> v = {5, 6, 7};
    const int val_view = b.addView(v.data(), 12);
    auto& acc = b.model().accessors[0];
    acc.sparse.isSparse = true;
    acc.sparse.count = 1;
    acc.sparse.indices.bufferView = idx_view;
    acc.sparse.indices.byteOffset = 0;
    acc.sparse.indices.componentType = kU8;
    acc.sparse.values.bufferView = val_view;
    acc.sparse.values.byteOffset = 0;
    expectFailure(b.write("sparse_bad.gltf"), {"accessor 0 (POSITION", "sparse index 9"});
  }
}

TEST(GltfLoaderErrors, References) {
  {
    Builder b = quadBuilder();
    b.model().nodes[0].mesh = 3;
    expectFailure(b.write("ref_mesh.gltf"), {"node 0 refers to mesh 3"});
  }
  {
    Builder b = quadBuilder([](Builder&, tinygltf::Primitive& p) { p.material = 2; });
    expectFailure(b.write("ref_material.gltf"), {"mesh 0 primitive 0 refers to material 2"});
  }
  {
    Builder b = quadBuilder();
    b.model().materials.resize(1);
    b.model().materials[0].pbrMetallicRoughness.baseColorTexture.index = 4;
    expectFailure(b.write("ref_texture.gltf"), {"material 0 baseColorTexture refers to texture 4"});
  }
  {
    Builder b = quadBuilder();
    b.model().materials.resize(1);
    b.model().materials[0].normalTexture.index = 0;
    b.model().textures.resize(1);
    b.model().textures[0].source = 3;
    expectFailure(b.write("ref_image.gltf"), {"texture 0 refers to image 3"});
  }
  {
    Builder b = quadBuilder();
    b.model().materials.resize(1);
    b.model().materials[0].normalTexture.index = 0;
    b.model().textures.resize(1);
    b.model().textures[0].source = 0;
    b.model().textures[0].sampler = 5;
    b.model().images.push_back(image(1, 1, 4, 0));
    expectFailure(b.write("ref_sampler.gltf"), {"texture 0 refers to sampler 5"});
  }
  {
    Builder b = quadBuilder();
    b.model().scenes[0].nodes = {0, 8};
    expectFailure(b.write("ref_node.gltf"), {"scene 0 refers to node 8"});
  }
  {
    Builder b = quadBuilder();
    b.model().nodes[0].children = {12};
    expectFailure(b.write("ref_child.gltf"), {"node 0 has child 12"});
  }
  {
    Builder b = quadBuilder();
    b.model().defaultScene = 3;
    expectFailure(b.write("ref_scene.gltf"), {"default scene 3"});
  }
  {  // node cycle 0 -> 1 -> 2 -> 1
    Builder b = quadBuilder();
    b.addNode(0, {2});
    b.addNode(0, {1});
    b.model().nodes[0].children = {1};
    expectFailure(b.write("cycle.gltf"), {"cycle"});
  }
  {  // a node with two parents
    Builder b = quadBuilder();
    const int shared = b.addNode(0);
    b.addNode(-1, {shared});
    b.model().nodes[0].children = {shared};
    b.model().scenes[0].nodes = {0, 2};
    expectFailure(b.write("two_parents.gltf"), {"node 1 is a child of both node 0 and node 2"});
  }
  {  // a material uses an image that cannot be decoded
    Builder b = quadBuilder();
    b.model().materials.resize(1);
    b.model().materials[0].pbrMetallicRoughness.baseColorTexture.index = 0;
    b.model().textures.resize(1);
    b.model().textures[0].source = 0;
    const std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8};
    tinygltf::Image img;
    img.bufferView = b.addView(junk.data(), junk.size());
    img.mimeType = "image/png";
    img.name = "junk";
    b.model().images.push_back(img);
    expectFailure(b.write("bad_image.glb", true), {"image 0 (\"junk\") could not be decoded"});
  }
  {  // a material uses an external image that is missing; unused missing images are fine
    Builder b = quadBuilder();
    const std::string path = b.write("missing_image.gltf");
    rewriteJson(path, [](nlohmann::json& j) {
      j["images"] = {{{"uri", "nowhere.png"}}, {{"uri", "unused.png"}}};
      j["textures"] = {{{"source", 0}}};
      j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    });
    expectFailure(path, {"image 0 (\"nowhere.png\") could not be read"});
    rewriteJson(path, [](nlohmann::json& j) { j.erase("materials"); });
    Scene scene;
    const Status s = load(path, &scene);
    EXPECT_TRUE(s.ok()) << s.error;
    EXPECT_TRUE(scene.textures.empty());
  }
}

TEST(GltfLoaderErrors, RequiredExtensions) {
  for (const char* ext : {"KHR_draco_mesh_compression", "KHR_texture_transform", "KHR_mesh_quantization"}) {
    SCOPED_TRACE(ext);
    Builder b = quadBuilder();
    b.model().extensionsUsed = {ext};
    b.model().extensionsRequired = {ext};
    expectFailure(b.write(std::string("required_") + ext + ".gltf"),
                  {std::string("requires extension ") + ext + ", which tessera does not support"});
    expectFailure(b.write(std::string("required_") + ext + ".glb", true), {ext});
  }
}

TEST(GltfLoaderErrors, NeverCrashOnMutations) {
  // Deterministic mini-fuzz over a small textured .glb and .gltf: truncations and byte flips
  // must give a clean error or a valid scene, never a crash or an exception.
  Builder b = quadBuilder([](Builder& b, tinygltf::Primitive& p) {
    p.attributes["TEXCOORD_0"] = b.add(std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}, kF32, kVec2);
    p.material = 0;
  });
  b.model().images.push_back(image(2, 2, 4, 3));
  b.model().textures.resize(1);
  b.model().textures[0].source = 0;
  b.model().materials.resize(1);
  b.model().materials[0].pbrMetallicRoughness.baseColorTexture.index = 0;
  std::mt19937 rng(1234);
  for (bool binary : {true, false}) {
    const std::string src = b.write(binary ? "fuzz_src.glb" : "fuzz_src.gltf", binary);
    const auto original = readBytes(src);
    const std::string path = tempPath(binary ? "fuzz.glb" : "fuzz.gltf");
    for (size_t keep = 0; keep < original.size(); keep += 13) {
      writeBytes(path, std::vector<uint8_t>(original.begin(), original.begin() + keep));
      Scene scene;
      const Status s = load(path, &scene);
      EXPECT_FALSE(s.ok()) << keep;
    }
    for (int iter = 0; iter < 400; ++iter) {
      auto bytes = original;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int f = 0; f < flips; ++f) {
        const size_t at = rng() % bytes.size();
        bytes[at] = binary ? static_cast<uint8_t>(rng()) : "0123456789-,:[]{}\"e."[rng() % 20];
      }
      writeBytes(path, bytes);
      Scene scene;
      const Status s = load(path, &scene);
      if (!s.ok()) {
        EXPECT_TRUE(contains(s.error, "fuzz.gl")) << s.error;
        EXPECT_TRUE(scene.meshes.empty());
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The shared Khronos assets

fs::path assetsDir() { return fs::path(TESSERA_SHARED_DIR) / "assets"; }

#define REQUIRE_ASSETS()                                                          \
  do {                                                                            \
    if (!fs::is_directory(assetsDir()))                                           \
      GTEST_SKIP() << "shared assets not found at " << assetsDir().string();      \
  } while (0)

struct Counts {
  size_t triangles_drawn = 0;
  size_t instances = 0;
};

Counts counts(const Scene& scene) {
  Counts c;
  c.instances = scene.instances.size();
  for (const Instance& inst : scene.instances) {
    for (const Primitive& p : scene.meshes[inst.mesh].primitives) c.triangles_drawn += p.indices.size() / 3;
  }
  return c;
}

Scene loadAsset(const std::string& relative) {
  Scene scene;
  const Status s = load((assetsDir() / relative).string(), &scene);
  EXPECT_TRUE(s.ok()) << s.error;
  return scene;
}

TEST(GltfAssets, EveryVariantLoads) {
  REQUIRE_ASSETS();
  int files = 0;
  for (const auto& model : fs::directory_iterator(assetsDir())) {
    if (!model.is_directory()) continue;
    for (const auto& variant : fs::directory_iterator(model.path())) {
      const std::string name = variant.path().filename().string();
      if (!variant.is_directory() || name.rfind("glTF", 0) != 0 || name == "glTF-Draco") continue;
      for (const auto& file : fs::directory_iterator(variant.path())) {
        const std::string ext = file.path().extension().string();
        if (ext != ".gltf" && ext != ".glb") continue;
        SCOPED_TRACE(file.path().string());
        Scene scene;
        std::vector<std::string> warnings;
        const Status s = load(file.path().string(), &scene, &warnings);
        EXPECT_TRUE(s.ok()) << s.error;
        EXPECT_GT(counts(scene).triangles_drawn, 0u);
        for (const Mesh& m : scene.meshes) {
          for (const Primitive& p : m.primitives) {
            EXPECT_EQ(p.normals.size(), p.positions.size());
            EXPECT_EQ(p.indices.size() % 3, 0u);
          }
        }
        ++files;
      }
    }
  }
  EXPECT_GE(files, 20);
}

TEST(GltfAssets, KnownCounts) {
  REQUIRE_ASSETS();
  struct Expect {
    const char* path;
    size_t triangles;
    size_t instances;
  } expects[] = {
      {"Box/glTF/Box.gltf", 12, 1},
      {"Box/glTF-Binary/Box.glb", 12, 1},
      {"Box/glTF-Embedded/Box.gltf", 12, 1},
      {"Duck/glTF/Duck.gltf", 4212, 1},
      {"Duck/glTF-Binary/Duck.glb", 4212, 1},
      {"Triangle/glTF/Triangle.gltf", 1, 1},
      {"TriangleWithoutIndices/glTF/TriangleWithoutIndices.gltf", 1, 1},
      {"StanfordBunny/glTF/StanfordBunny.gltf", 69451, 1},
      {"DamagedHelmet/glTF-Binary/DamagedHelmet.glb", 15452, 1},
      {"AlphaBlendModeTest/glTF/AlphaBlendModeTest.gltf", 61, 9},
      {"TextureSettingsTest/glTF/TextureSettingsTest.gltf", 72, 10},
  };
  for (const Expect& e : expects) {
    SCOPED_TRACE(e.path);
    const Scene scene = loadAsset(e.path);
    const Counts c = counts(scene);
    EXPECT_EQ(c.triangles_drawn, e.triangles);
    EXPECT_EQ(c.instances, e.instances);
  }
}

// Generated tangents against the ones an exporter wrote (Avocado's TANGENT, MikkTSpace): the
// same handedness and nearly the same direction on almost every vertex; and a normal-mapped
// file without TANGENT (DamagedHelmet) gets them on load.
TEST(GltfAssets, GeneratedTangentsAgreeWithTheFiles) {
  REQUIRE_ASSETS();
  const Scene avocado = loadAsset("Avocado/glTF/Avocado.gltf");
  ASSERT_FALSE(avocado.meshes.empty());
  Primitive p = avocado.meshes[0].primitives[0];
  ASSERT_EQ(p.tangents.size(), p.positions.size());
  const std::vector<glm::vec4> file = p.tangents;
  ASSERT_TRUE(generateTangents(p, 0));
  size_t same_hand = 0, close = 0;
  for (size_t i = 0; i < file.size(); ++i) {
    same_hand += (file[i].w < 0) == (p.tangents[i].w < 0);
    close += glm::dot(glm::normalize(glm::vec3(file[i])), glm::vec3(p.tangents[i])) > 0.95f;
  }
  EXPECT_GE(same_hand, file.size() * 99 / 100) << file.size() << " vertices";
  EXPECT_GE(close, file.size() * 98 / 100) << file.size() << " vertices";

  const Scene helmet = loadAsset("DamagedHelmet/glTF-Binary/DamagedHelmet.glb");
  ASSERT_FALSE(helmet.meshes.empty());
  const Primitive& h = helmet.meshes[0].primitives[0];
  EXPECT_GE(helmet.materials.at(size_t(h.material)).normal_texture.texture, 0);
  EXPECT_EQ(h.tangents.size(), h.positions.size());
}

TEST(GltfAssets, Buggy) {
  REQUIRE_ASSETS();
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = loadAsset("Buggy/glTF-derived-from-Draco/Buggy.gltf");
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("Buggy loaded in %.1f ms\n", ms);
  EXPECT_EQ(counts(scene).triangles_drawn, 474329u);
  size_t prims = 0;
  for (const Mesh& m : scene.meshes) prims += m.primitives.size();
  EXPECT_EQ(prims, 148u);
  EXPECT_GT(scene.instances.size(), scene.meshes.size());  // meshes re-used by nodes
  EXPECT_EQ(scene.materials.size(), 148u);
}

TEST(GltfAssets, Features) {
  REQUIRE_ASSETS();
  {
    const Scene bunny = loadAsset("StanfordBunny/glTF/StanfordBunny.gltf");
    ASSERT_EQ(bunny.meshes.size(), 1u);
    EXPECT_EQ(bunny.meshes[0].primitives[0].positions.size(), 34834u);
    // The point of this asset: its indices are UNSIGNED_INT (values stay below 65536).
    nlohmann::json j;
    std::ifstream(assetsDir() / "StanfordBunny/glTF/StanfordBunny.gltf") >> j;
    const int indices = j["meshes"][0]["primitives"][0]["indices"];
    EXPECT_EQ(j["accessors"][indices]["componentType"], kU32);
  }
  {
    const Scene multi = loadAsset("MultiUVTest/glTF/MultiUVTest.gltf");
    ASSERT_FALSE(multi.meshes.empty());
    // Its texCoord 1 belongs to the emissive texture, which tessera does not read.
    EXPECT_EQ(multi.meshes[0].primitives[0].uv1.size(), multi.meshes[0].primitives[0].uv0.size());
    EXPECT_FALSE(multi.meshes[0].primitives[0].uv1.empty());
  }
  {
    const Scene colors = loadAsset("BoxVertexColors/glTF/BoxVertexColors.gltf");
    ASSERT_FALSE(colors.meshes.empty());
    EXPECT_FALSE(colors.meshes[0].primitives[0].colors.empty());
  }
  {
    const Scene helmet = loadAsset("DamagedHelmet/glTF-Binary/DamagedHelmet.glb");
    ASSERT_EQ(helmet.materials.size(), 1u);
    const int n = helmet.materials[0].normal_texture.texture;
    ASSERT_GE(n, 0);
    EXPECT_FALSE(helmet.textures[n].srgb);
    EXPECT_EQ(helmet.textures[n].levels[0].width, 2048);
    const int base = helmet.materials[0].base_color_texture.texture;
    ASSERT_GE(base, 0);
    EXPECT_TRUE(helmet.textures[base].srgb);
    EXPECT_EQ(helmet.textures.size(), 2u);  // metallic/occlusion/emissive images not loaded
  }
  {
    const Scene duck = loadAsset("Duck/glTF/Duck.gltf");
    ASSERT_EQ(duck.instances.size(), 1u);
    EXPECT_NEAR(glm::length(glm::vec3(duck.instances[0].world[0])), 0.01f, 1e-6f);  // matrix scale
  }
  {
    const Scene alpha = loadAsset("AlphaBlendModeTest/glTF/AlphaBlendModeTest.gltf");
    std::set<float> cutoffs;
    int blend = 0;
    for (const Material& m : alpha.materials) {
      if (m.alpha_mode == AlphaMode::kMask) cutoffs.insert(m.alpha_cutoff);
      blend += m.alpha_mode == AlphaMode::kBlend;
    }
    EXPECT_EQ(cutoffs, (std::set<float>{0.25f, 0.5f, 0.75f}));
    EXPECT_GE(blend, 1);
  }
  {
    const Scene settings = loadAsset("TextureSettingsTest/glTF/TextureSettingsTest.gltf");
    std::set<Wrap> wraps;
    for (const Material& m : settings.materials) {
      if (m.base_color_texture.texture >= 0) wraps.insert(m.base_color_texture.sampler.wrap_s);
    }
    EXPECT_EQ(wraps.size(), 3u);  // REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT
  }
}

TEST(GltfAssets, DracoFailsNamingTheExtension) {
  REQUIRE_ASSETS();
  const std::string path = (assetsDir() / "Duck/glTF-Draco/Duck.gltf").string();
  expectFailure(path, {"KHR_draco_mesh_compression"});
}

}  // namespace
}  // namespace tessera
