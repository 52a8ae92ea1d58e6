// glTF 2.0 -> tessera::Scene.
//
// tinygltf parses the JSON and fetches the buffers (external files, data: URIs, the GLB BIN
// chunk). It checks little beyond that, so everything it hands over is validated here before
// a byte is read: accessor/bufferView/buffer bounds, component types, index values, object
// references, the node hierarchy. Images are not decoded by tinygltf: its image callback only
// keeps the encoded bytes, and only the images some material uses are decoded (stb_image).
//
// Sparse accessors are supported (dense data or zeros, then the sparse substitution).
// Accessors without a bufferView (all zeros) are limited to kMaxZeroElements elements so that
// a tiny malicious file cannot ask for gigabytes.
#include "tessera/gltf.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tiny_gltf.h>

namespace tessera {
namespace {

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kUnsignedByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int kUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

constexpr size_t kMaxZeroElements = size_t(1) << 24;
constexpr int kMaxImageSize = 32768;  // makeTexture's limit

// Extensions tessera implements. None yet: every required extension fails the load.
bool isSupportedExtension(const std::string& /*name*/) { return false; }

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

const char* componentTypeName(int type) {
  switch (type) {
    case kByte: return "BYTE";
    case kUnsignedByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUnsignedShort: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
    case kUnsignedInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
    default: return "unknown";
  }
}

// Bytes per component of the component types glTF 2.0 allows (0: not allowed).
size_t componentSize(int type) {
  switch (type) {
    case kByte:
    case kUnsignedByte: return 1;
    case kShort:
    case kUnsignedShort: return 2;
    case kUnsignedInt:
    case kFloat: return 4;
    default: return 0;
  }
}

// Components of SCALAR and VECn (0: a matrix or an unknown type; tessera reads none).
int vectorComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown";
  }
}

const char* modeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return "unknown";
  }
}

// What an accessor may hold for a given use.
enum AllowedComponents : unsigned {
  kAllowFloat = 1u,
  kAllowNormalizedU8U16 = 2u,  // normalized UNSIGNED_BYTE / UNSIGNED_SHORT
  kAllowUnsignedInts = 4u,     // UNSIGNED_BYTE / SHORT / INT, as integers (indices)
};

struct AccessorRule {
  int min_components;
  int max_components;
  unsigned allowed;
  const char* expected;  // for messages
};

constexpr AccessorRule kVec3Float{3, 3, kAllowFloat, "VEC3 FLOAT"};
constexpr AccessorRule kVec4Float{4, 4, kAllowFloat, "VEC4 FLOAT"};
constexpr AccessorRule kTexcoordRule{2, 2, kAllowFloat | kAllowNormalizedU8U16,
                                     "VEC2 FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT"};
constexpr AccessorRule kColorRule{3, 4, kAllowFloat | kAllowNormalizedU8U16,
                                  "VEC3/VEC4 FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT"};
constexpr AccessorRule kIndexRule{1, 1, kAllowUnsignedInts,
                                  "SCALAR UNSIGNED_BYTE/UNSIGNED_SHORT/UNSIGNED_INT"};

bool componentAllowed(const AccessorRule& rule, int type, bool normalized) {
  if (type == kFloat) return (rule.allowed & kAllowFloat) != 0;
  if ((rule.allowed & kAllowUnsignedInts) &&
      (type == kUnsignedByte || type == kUnsignedShort || type == kUnsignedInt)) {
    return true;  // the normalized flag is meaningless for indices: ignored
  }
  if ((rule.allowed & kAllowNormalizedU8U16) && normalized &&
      (type == kUnsignedByte || type == kUnsignedShort)) {
    return true;
  }
  return false;
}

// A validated accessor: element i (of `components` components) starts at data + i * stride.
// data is null when the accessor has no bufferView (all zeros).
struct AccessorView {
  const uint8_t* data = nullptr;
  size_t stride = 0;
  size_t count = 0;
  int component_type = 0;
  int components = 0;
  bool normalized = false;
};

// glTF's normalized-integer rules (spec 3.11, "Animations" / accessor normalization).
template <typename T, bool kNormalized>
inline float toFloat(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::is_same_v<T, float>) {
    return v;
  } else if constexpr (!kNormalized) {
    return static_cast<float>(v);
  } else if constexpr (std::is_same_v<T, uint8_t>) {
    return static_cast<float>(v) / 255.0f;
  } else if constexpr (std::is_same_v<T, uint16_t>) {
    return static_cast<float>(v) / 65535.0f;
  } else if constexpr (std::is_same_v<T, uint32_t>) {
    return static_cast<float>(static_cast<double>(v) / 4294967295.0);
  } else if constexpr (std::is_same_v<T, int8_t>) {
    return std::max(static_cast<float>(v) / 127.0f, -1.0f);
  } else {
    static_assert(std::is_same_v<T, int16_t>, "unexpected component type");
    return std::max(static_cast<float>(v) / 32767.0f, -1.0f);
  }
}

template <typename T, bool kNormalized>
void decodeRun(const AccessorView& v, float* dst, int dst_components) {
  const uint8_t* src = v.data;
  const int n = v.components;
  for (size_t i = 0; i < v.count; ++i, src += v.stride, dst += dst_components) {
    for (int c = 0; c < n; ++c) dst[c] = toFloat<T, kNormalized>(src + c * sizeof(T));
  }
}

// Writes components [0, v.components) of every element; the rest of dst is left as it is.
void decodeFloats(const AccessorView& v, float* dst, int dst_components) {
  if (v.data == nullptr) {
    for (size_t i = 0; i < v.count; ++i) {
      for (int c = 0; c < v.components; ++c) dst[i * dst_components + c] = 0.0f;
    }
    return;
  }
  const bool norm = v.normalized;
  switch (v.component_type) {
    case kFloat: return decodeRun<float, false>(v, dst, dst_components);
    case kUnsignedByte:
      return norm ? decodeRun<uint8_t, true>(v, dst, dst_components)
                  : decodeRun<uint8_t, false>(v, dst, dst_components);
    case kUnsignedShort:
      return norm ? decodeRun<uint16_t, true>(v, dst, dst_components)
                  : decodeRun<uint16_t, false>(v, dst, dst_components);
    case kUnsignedInt:
      return norm ? decodeRun<uint32_t, true>(v, dst, dst_components)
                  : decodeRun<uint32_t, false>(v, dst, dst_components);
    case kByte:
      return norm ? decodeRun<int8_t, true>(v, dst, dst_components)
                  : decodeRun<int8_t, false>(v, dst, dst_components);
    case kShort:
      return norm ? decodeRun<int16_t, true>(v, dst, dst_components)
                  : decodeRun<int16_t, false>(v, dst, dst_components);
    default: return;  // excluded by validation
  }
}

template <typename T>
void decodeIndexRun(const uint8_t* src, size_t stride, size_t count, uint32_t* dst) {
  for (size_t i = 0; i < count; ++i, src += stride) {
    T v;
    std::memcpy(&v, src, sizeof(T));
    dst[i] = v;
  }
}

void decodeIndices(const uint8_t* src, size_t stride, size_t count, int type, uint32_t* dst) {
  if (src == nullptr) {
    std::fill(dst, dst + count, 0u);
    return;
  }
  switch (type) {
    case kUnsignedByte: return decodeIndexRun<uint8_t>(src, stride, count, dst);
    case kUnsignedShort: return decodeIndexRun<uint16_t>(src, stride, count, dst);
    case kUnsignedInt: return decodeIndexRun<uint32_t>(src, stride, count, dst);
    default: return;
  }
}

bool allFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// tinygltf's image callback: keep the encoded bytes of uri/data-URI images, decode nothing
// (only the images materials use are decoded, later). bufferView images are read from the
// (validated) buffers later, so their unchecked pointer is not touched here.
bool keepImageBytes(tinygltf::Image* image, const int image_index, std::string* /*err*/,
                    std::string* /*warn*/, int /*req_width*/, int /*req_height*/,
                    const unsigned char* bytes, int size, void* user_data) {
  if (image->bufferView >= 0 || image_index < 0 || bytes == nullptr || size <= 0) return true;
  auto* store = static_cast<std::vector<std::vector<uint8_t>>*>(user_data);
  if (store->size() <= static_cast<size_t>(image_index)) store->resize(image_index + 1);
  (*store)[image_index].assign(bytes, bytes + size);
  return true;
}

void appendLines(const std::string& text, const std::string& prefix,
                 std::vector<std::string>* out) {
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out->push_back(prefix + line);
    start = end + 1;
  }
}

std::string joinLines(const std::string& text) {
  std::vector<std::string> lines;
  appendLines(text, "", &lines);
  std::string joined;
  for (const std::string& line : lines) {
    if (!joined.empty()) joined += "; ";
    joined += line;
  }
  return joined;
}

Status readWholeFile(const std::string& path, std::vector<uint8_t>* bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return Status::failure("cannot open the file (no such file)");
  }
  if (!std::filesystem::is_regular_file(status)) return Status::failure("not a regular file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return Status::failure(std::string("cannot open the file (") + std::strerror(errno) + ")");
  }
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::failure("cannot read the file");
  if (static_cast<uint64_t>(size) >= (uint64_t(1) << 32)) {
    return Status::failure("the file is 4 GiB or larger, which glTF does not allow");
  }
  bytes->resize(static_cast<size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes->data()), size)) {
    return Status::failure("cannot read the file");
  }
  return Status::success();
}

// The checks that must come before tinygltf: JSON syntax (for a clear message), the asset
// version, and extensionsRequired (tinygltf fails Draco files in its own words, or not at all).
Status checkJson(const char* text, size_t size, std::vector<std::string>* warnings,
                 const std::string& prefix) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text, text + size);
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (!what.empty() && what[0] == '[' && bracket != std::string::npos) what.erase(0, bracket + 2);
    return Status::failure("invalid JSON: " + what);
  }
  if (!root.is_object()) return Status::failure("not a glTF file (the JSON root is not an object)");
  const auto asset = root.find("asset");
  if (asset == root.end() || !asset->is_object()) {
    return Status::failure("not a glTF file (no \"asset\" object)");
  }
  const auto version = asset->find("version");
  if (version == asset->end() || !version->is_string()) {
    return Status::failure("not a glTF file (no asset.version)");
  }
  const std::string v = version->get<std::string>();
  if (v.size() < 2 || v[0] != '2' || v[1] != '.') {
    return Status::failure("glTF version " + quoted(v) + " is not supported (tessera reads 2.x)");
  }

  std::vector<std::string> required;
  const auto req = root.find("extensionsRequired");
  if (req != root.end()) {
    if (!req->is_array()) return Status::failure("extensionsRequired is not an array");
    for (const auto& e : *req) {
      if (!e.is_string()) return Status::failure("extensionsRequired holds a non-string");
      required.push_back(e.get<std::string>());
    }
  }
  std::vector<std::string> unsupported;
  for (const std::string& e : required) {
    if (!isSupportedExtension(e)) unsupported.push_back(e);
  }
  if (!unsupported.empty()) {
    std::string list;
    for (size_t i = 0; i < unsupported.size(); ++i) list += (i ? ", " : "") + unsupported[i];
    return Status::failure(std::string(unsupported.size() == 1 ? "requires extension "
                                                               : "requires extensions ") +
                           list + ", which tessera does not support");
  }
  const auto used = root.find("extensionsUsed");
  if (used != root.end() && used->is_array()) {
    for (const auto& e : *used) {
      if (!e.is_string()) continue;
      const std::string name = e.get<std::string>();
      if (!isSupportedExtension(name) &&
          std::find(required.begin(), required.end(), name) == required.end()) {
        warnings->push_back(prefix + "uses extension " + name + ", which tessera ignores");
      }
    }
  }
  return Status::success();
}

class Loader {
 public:
  Loader(const tinygltf::Model& model, const std::vector<std::vector<uint8_t>>& image_bytes,
         const GltfLoadOptions& options, const std::string& prefix,
         std::vector<std::string>* warnings)
      : model_(model), image_bytes_(image_bytes), options_(options), prefix_(prefix),
        warnings_(warnings) {}

  Status run(Scene* scene);

 private:
  void warn(const std::string& message) { warnings_->push_back(prefix_ + message); }

  Status viewBufferRange(int buffer_view, size_t offset, size_t bytes, const std::string& label,
                         const uint8_t** data) const;
  Status viewAccessor(int index, const AccessorRule& rule, const std::string& role,
                      AccessorView* view) const;
  Status sparseTargets(int index, const std::string& label, const AccessorView& dense,
                       std::vector<uint32_t>* targets, AccessorView* values) const;
  template <int N>
  Status readVectors(int index, const AccessorRule& rule, const std::string& role,
                     std::vector<glm::vec<N, float, glm::defaultp>>* out) const;
  Status readIndices(int index, const std::string& role, std::vector<uint32_t>* out) const;

  Status convertMesh(int mesh_index, Mesh* out);
  Status convertPrimitive(int mesh_index, int prim_index, Primitive* out, bool* drawn);
  Status convertSamplers();
  Status convertMaterials(Scene* scene);
  Status textureRef(int material_index, const char* slot, int texture_index, int texcoord,
                    bool srgb, TextureRef* ref);
  Status makeTextures(Scene* scene);
  Status makeImageTextures(int image_index, Scene* scene) const;
  Status decodeImage(int image_index, std::vector<uint8_t>* rgba, int* width, int* height) const;
  Status localMatrix(int node_index, glm::dmat4* m) const;
  Status buildInstances(Scene* scene, std::vector<int>* used_meshes);

  const tinygltf::Model& model_;
  const std::vector<std::vector<uint8_t>>& image_bytes_;
  const GltfLoadOptions& options_;
  const std::string& prefix_;
  std::vector<std::string>* warnings_;

  std::vector<Sampler> samplers_;
  struct PendingTexture {
    int image;
    bool srgb;
  };
  std::vector<PendingTexture> pending_textures_;
  std::vector<int> texture_of_image_[2];  // [srgb] image -> Scene::textures index, -1
  bool warned_morph_ = false;
};

Status Loader::viewBufferRange(int buffer_view, size_t offset, size_t bytes,
                               const std::string& label, const uint8_t** data) const {
  if (buffer_view < 0 || static_cast<size_t>(buffer_view) >= model_.bufferViews.size()) {
    return Status::failure(label + " refers to bufferView " + std::to_string(buffer_view) +
                           ", which does not exist (the file has " +
                           std::to_string(model_.bufferViews.size()) + ")");
  }
  const tinygltf::BufferView& bv = model_.bufferViews[buffer_view];
  const std::string bv_label = "bufferView " + std::to_string(buffer_view);
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model_.buffers.size()) {
    return Status::failure(bv_label + " refers to buffer " + std::to_string(bv.buffer) +
                           ", which does not exist");
  }
  const size_t buffer_size = model_.buffers[bv.buffer].data.size();
  if (bv.byteOffset > buffer_size || bv.byteLength > buffer_size - bv.byteOffset) {
    return Status::failure(bv_label + " (bytes " + std::to_string(bv.byteOffset) + " + " +
                           std::to_string(bv.byteLength) + ") lies outside buffer " +
                           std::to_string(bv.buffer) + " (" + std::to_string(buffer_size) +
                           " bytes)");
  }
  if (offset > bv.byteLength || bytes > bv.byteLength - offset) {
    return Status::failure(label + " reads past the end of " + bv_label + " (offset " +
                           std::to_string(offset) + " + " + std::to_string(bytes) +
                           " bytes > " + std::to_string(bv.byteLength) + ")");
  }
  *data = model_.buffers[bv.buffer].data.data() + bv.byteOffset + offset;
  return Status::success();
}

Status Loader::viewAccessor(int index, const AccessorRule& rule, const std::string& role,
                            AccessorView* view) const {
  const std::string label = "accessor " + std::to_string(index) + " (" + role + ")";
  if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size()) {
    return Status::failure(label + " does not exist (the file has " +
                           std::to_string(model_.accessors.size()) + " accessors)");
  }
  const tinygltf::Accessor& acc = model_.accessors[index];
  const size_t component_size = componentSize(acc.componentType);
  if (component_size == 0) {
    return Status::failure(label + " has invalid component type " +
                           std::to_string(acc.componentType));
  }
  const int components = vectorComponents(acc.type);
  if (components < rule.min_components || components > rule.max_components ||
      !componentAllowed(rule, acc.componentType, acc.normalized)) {
    return Status::failure(label + " is " + typeName(acc.type) + " " +
                           (acc.normalized ? "normalized " : "") +
                           componentTypeName(acc.componentType) + ", but must be " +
                           rule.expected);
  }
  if (acc.count == 0) return Status::failure(label + " has count 0");
  const size_t element_size = component_size * components;

  view->count = acc.count;
  view->component_type = acc.componentType;
  view->components = components;
  view->normalized = acc.normalized;
  view->stride = element_size;
  view->data = nullptr;
  if (acc.bufferView < 0) {
    if (acc.count > kMaxZeroElements) {
      return Status::failure(label + " has no bufferView and " + std::to_string(acc.count) +
                             " elements (more than tessera accepts for all-zero data)");
    }
    return Status::success();
  }
  if (static_cast<size_t>(acc.bufferView) >= model_.bufferViews.size()) {
    return Status::failure(label + " refers to bufferView " + std::to_string(acc.bufferView) +
                           ", which does not exist (the file has " +
                           std::to_string(model_.bufferViews.size()) + ")");
  }
  const tinygltf::BufferView& bv = model_.bufferViews[acc.bufferView];
  const size_t stride = bv.byteStride != 0 ? bv.byteStride : element_size;
  if (stride < element_size) {
    return Status::failure(label + " has " + std::to_string(element_size) +
                           "-byte elements, more than the byteStride " +
                           std::to_string(stride) + " of bufferView " +
                           std::to_string(acc.bufferView));
  }
  // offset + stride * (count - 1) + element_size <= byteLength, without overflow.
  const size_t length = bv.byteLength;
  const bool fits = acc.byteOffset <= length && element_size <= length - acc.byteOffset &&
                    acc.count - 1 <= (length - acc.byteOffset - element_size) / stride;
  if (!fits) {
    return Status::failure(label + " reads past the end of bufferView " +
                           std::to_string(acc.bufferView) + " (offset " +
                           std::to_string(acc.byteOffset) + ", " + std::to_string(acc.count) +
                           " elements of " + std::to_string(element_size) +
                           " bytes, stride " + std::to_string(stride) + "; the bufferView has " +
                           std::to_string(length) + " bytes)");
  }
  const uint8_t* base = nullptr;
  Status s = viewBufferRange(acc.bufferView, 0, length, label, &base);
  if (!s.ok()) return s;
  view->data = base + acc.byteOffset;
  view->stride = stride;
  return Status::success();
}

// The sparse part of accessor `index`: the element indices it replaces (validated against
// dense.count) and a view of the replacement values (same type as the dense view).
Status Loader::sparseTargets(int index, const std::string& label, const AccessorView& dense,
                             std::vector<uint32_t>* targets, AccessorView* values) const {
  const tinygltf::Accessor& acc = model_.accessors[index];
  const auto& sparse = acc.sparse;
  if (sparse.count <= 0 || static_cast<size_t>(sparse.count) > dense.count) {
    return Status::failure(label + " has a sparse count of " + std::to_string(sparse.count) +
                           " (must be 1.." + std::to_string(dense.count) + ")");
  }
  const size_t count = static_cast<size_t>(sparse.count);
  const int index_type = sparse.indices.componentType;
  if (index_type != kUnsignedByte && index_type != kUnsignedShort && index_type != kUnsignedInt) {
    return Status::failure(label + " has sparse indices of component type " +
                           componentTypeName(index_type) +
                           " (must be UNSIGNED_BYTE/UNSIGNED_SHORT/UNSIGNED_INT)");
  }
  if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
    return Status::failure(label + " has a negative sparse byteOffset");
  }
  const size_t index_size = componentSize(index_type);
  const uint8_t* index_data = nullptr;
  Status s = viewBufferRange(sparse.indices.bufferView, sparse.indices.byteOffset,
                             count * index_size, label + " sparse indices", &index_data);
  if (!s.ok()) return s;
  const size_t element_size = componentSize(dense.component_type) * dense.components;
  const uint8_t* value_data = nullptr;
  s = viewBufferRange(sparse.values.bufferView, sparse.values.byteOffset, count * element_size,
                      label + " sparse values", &value_data);
  if (!s.ok()) return s;
  targets->resize(count);
  decodeIndices(index_data, index_size, count, index_type, targets->data());
  for (size_t k = 0; k < count; ++k) {
    if ((*targets)[k] >= dense.count) {
      return Status::failure(label + " has sparse index " + std::to_string((*targets)[k]) +
                             " (entry " + std::to_string(k) + "), but only " +
                             std::to_string(dense.count) + " elements");
    }
  }
  *values = dense;
  values->data = value_data;
  values->stride = element_size;
  values->count = count;
  return Status::success();
}

template <int N>
Status Loader::readVectors(int index, const AccessorRule& rule, const std::string& role,
                           std::vector<glm::vec<N, float, glm::defaultp>>* out) const {
  using Vec = glm::vec<N, float, glm::defaultp>;
  static_assert(sizeof(Vec) == N * sizeof(float), "glm vectors must be tightly packed");
  AccessorView view;
  Status s = viewAccessor(index, rule, role, &view);
  if (!s.ok()) return s;
  Vec fill(0.0f);
  if constexpr (N == 4) fill.w = 1.0f;  // COLOR_0 VEC3 -> alpha 1
  out->assign(view.count, fill);
  float* dst = reinterpret_cast<float*>(out->data());
  decodeFloats(view, dst, N);
  if (model_.accessors[index].sparse.isSparse) {
    std::vector<uint32_t> targets;
    AccessorView values;
    s = sparseTargets(index, "accessor " + std::to_string(index) + " (" + role + ")", view,
                      &targets, &values);
    if (!s.ok()) return s;
    std::vector<float> replacement(values.count * N);
    decodeFloats(values, replacement.data(), N);
    for (size_t k = 0; k < targets.size(); ++k) {
      for (int c = 0; c < view.components; ++c) {
        dst[size_t(targets[k]) * N + c] = replacement[k * N + c];
      }
    }
  }
  return Status::success();
}

Status Loader::readIndices(int index, const std::string& role, std::vector<uint32_t>* out) const {
  AccessorView view;
  Status s = viewAccessor(index, kIndexRule, role, &view);
  if (!s.ok()) return s;
  out->resize(view.count);
  decodeIndices(view.data, view.stride, view.count, view.component_type, out->data());
  if (model_.accessors[index].sparse.isSparse) {
    std::vector<uint32_t> targets;
    AccessorView values;
    s = sparseTargets(index, "accessor " + std::to_string(index) + " (" + role + ")", view,
                      &targets, &values);
    if (!s.ok()) return s;
    std::vector<uint32_t> replacement(values.count);
    decodeIndices(values.data, values.stride, values.count, values.component_type,
                  replacement.data());
    for (size_t k = 0; k < targets.size(); ++k) (*out)[targets[k]] = replacement[k];
  }
  return Status::success();
}

Status Loader::convertPrimitive(int mesh_index, int prim_index, Primitive* out, bool* drawn) {
  const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
  const tinygltf::Primitive& gp = mesh.primitives[prim_index];
  const std::string where =
      "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(prim_index);
  *drawn = false;

  const int mode = gp.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
      mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) {
    warn("mesh " + std::to_string(mesh_index) +
         (mesh.name.empty() ? "" : " (" + quoted(mesh.name) + ")") + " primitive " +
         std::to_string(prim_index) + " has mode " + modeName(mode) +
         ", which tessera does not draw: skipped");
    return Status::success();
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    return Status::failure(where + " has invalid mode " + std::to_string(mode));
  }
  if (gp.material < -1 || gp.material >= static_cast<int>(model_.materials.size())) {
    return Status::failure(where + " refers to material " + std::to_string(gp.material) +
                           ", which does not exist (the file has " +
                           std::to_string(model_.materials.size()) + ")");
  }
  if (!gp.targets.empty() && !warned_morph_) {
    warned_morph_ = true;
    warn("morph targets are ignored");
  }
  out->material = gp.material;

  // One map lookup per attribute, none per element.
  auto attribute = [&gp](const char* name) {
    const auto it = gp.attributes.find(name);
    return it == gp.attributes.end() ? -2 : it->second;  // -2: absent (-1 would be invalid)
  };
  const int position = attribute("POSITION");
  if (position == -2) return Status::failure(where + " has no POSITION attribute");
  Status s = readVectors<3>(position, kVec3Float, "POSITION of " + where, &out->positions);
  if (!s.ok()) return s;
  const size_t vertex_count = out->positions.size();
  if (vertex_count > std::numeric_limits<uint32_t>::max()) {
    return Status::failure(where + " has more than 2^32 - 1 vertices");
  }

  auto check_count = [&](int accessor, const char* name, size_t count) {
    if (count == vertex_count) return Status::success();
    return Status::failure("accessor " + std::to_string(accessor) + " (" + name + " of " + where +
                           ") has " + std::to_string(count) + " elements, but POSITION has " +
                           std::to_string(vertex_count));
  };
  auto read_optional = [&](const char* name, const AccessorRule& rule, auto* dst) {
    const int accessor = attribute(name);
    if (accessor == -2) return Status::success();
    Status st = readVectors(accessor, rule, std::string(name) + " of " + where, dst);
    if (!st.ok()) return st;
    return check_count(accessor, name, dst->size());
  };
  if (!(s = read_optional("NORMAL", kVec3Float, &out->normals)).ok()) return s;
  if (!(s = read_optional("TANGENT", kVec4Float, &out->tangents)).ok()) return s;
  if (!(s = read_optional("TEXCOORD_0", kTexcoordRule, &out->uv0)).ok()) return s;
  if (!(s = read_optional("TEXCOORD_1", kTexcoordRule, &out->uv1)).ok()) return s;
  if (!(s = read_optional("COLOR_0", kColorRule, &out->colors)).ok()) return s;

  std::vector<uint32_t> indices;
  if (gp.indices >= 0) {
    s = readIndices(gp.indices, "indices of " + where, &indices);
    if (!s.ok()) return s;
    uint32_t max_index = 0;
    for (uint32_t i : indices) max_index = std::max(max_index, i);
    if (max_index >= vertex_count) {
      const size_t at = static_cast<size_t>(
          std::find_if(indices.begin(), indices.end(),
                       [&](uint32_t i) { return i >= vertex_count; }) -
          indices.begin());
      return Status::failure("accessor " + std::to_string(gp.indices) + " (indices of " + where +
                             ") holds index " + std::to_string(indices[at]) + " at position " +
                             std::to_string(at) + ", but the primitive has only " +
                             std::to_string(vertex_count) + " vertices");
    }
  } else if (gp.indices != -1) {
    return Status::failure(where + " refers to indices accessor " + std::to_string(gp.indices) +
                           ", which does not exist");
  } else {
    indices.resize(vertex_count);
    for (size_t i = 0; i < vertex_count; ++i) indices[i] = static_cast<uint32_t>(i);
  }

  const size_t n = indices.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0) {
      warn(where + " has " + std::to_string(n) +
           " vertices/indices, not a multiple of 3: the last incomplete triangle is dropped");
    }
    indices.resize(n - n % 3);
    out->indices = std::move(indices);
  } else if (n >= 3) {
    out->indices.resize((n - 2) * 3);
    uint32_t* dst = out->indices.data();
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // Odd triangles swap their first two vertices so that all keep the first's winding.
      for (size_t i = 0; i + 2 < n; ++i, dst += 3) {
        const bool odd = (i & 1) != 0;
        dst[0] = indices[odd ? i + 1 : i];
        dst[1] = indices[odd ? i : i + 1];
        dst[2] = indices[i + 2];
      }
    } else {
      for (size_t i = 0; i + 2 < n; ++i, dst += 3) {
        dst[0] = indices[0];
        dst[1] = indices[i + 1];
        dst[2] = indices[i + 2];
      }
    }
  }

  if (out->normals.empty()) generateNormals(*out, options_.crease_degrees);
  if (gp.material >= 0 && out->tangents.empty()) {  // normal maps need tangents: made from the uv
    const tinygltf::NormalTextureInfo& normal = model_.materials[size_t(gp.material)].normalTexture;
    if (normal.index >= 0) generateTangents(*out, normal.texCoord);
  }
  *drawn = true;
  return Status::success();
}

Status Loader::convertMesh(int mesh_index, Mesh* out) {
  const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
  out->name = mesh.name;
  out->primitives.reserve(mesh.primitives.size());
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    Primitive prim;
    bool drawn = false;
    Status s = convertPrimitive(mesh_index, static_cast<int>(p), &prim, &drawn);
    if (!s.ok()) return s;
    if (drawn) out->primitives.push_back(std::move(prim));
  }
  return Status::success();
}

Status Loader::convertSamplers() {
  samplers_.resize(model_.samplers.size());
  for (size_t i = 0; i < model_.samplers.size(); ++i) {
    const tinygltf::Sampler& gs = model_.samplers[i];
    Sampler& ts = samplers_[i];
    const std::string label = "sampler " + std::to_string(i);
    auto wrap = [&](int value, const char* axis, Wrap* dst) {
      switch (value) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT: *dst = Wrap::kRepeat; break;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: *dst = Wrap::kClampToEdge; break;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: *dst = Wrap::kMirroredRepeat; break;
        default:
          warn(label + " has invalid " + axis + " " + std::to_string(value) + ": using REPEAT");
          *dst = Wrap::kRepeat;
      }
    };
    wrap(gs.wrapS, "wrapS", &ts.wrap_s);
    wrap(gs.wrapT, "wrapT", &ts.wrap_t);
    switch (gs.magFilter) {
      case -1: break;  // undefined: the default
      case TINYGLTF_TEXTURE_FILTER_NEAREST: ts.mag_linear = false; break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR: ts.mag_linear = true; break;
      default:
        warn(label + " has invalid magFilter " + std::to_string(gs.magFilter) +
             ": using LINEAR");
    }
    switch (gs.minFilter) {
      case -1: break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST: ts.min_linear = false; ts.mip = MipFilter::kNone; break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR: ts.min_linear = true; ts.mip = MipFilter::kNone; break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        ts.min_linear = false; ts.mip = MipFilter::kNearest; break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        ts.min_linear = true; ts.mip = MipFilter::kNearest; break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
        ts.min_linear = false; ts.mip = MipFilter::kLinear; break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
        ts.min_linear = true; ts.mip = MipFilter::kLinear; break;
      default:
        warn(label + " has invalid minFilter " + std::to_string(gs.minFilter) +
             ": using LINEAR_MIPMAP_LINEAR");
    }
  }
  return Status::success();
}

Status Loader::textureRef(int material_index, const char* slot, int texture_index, int texcoord,
                          bool srgb, TextureRef* ref) {
  *ref = TextureRef{};
  if (texture_index < 0) return Status::success();  // tinygltf: -1 = absent
  const std::string label = "material " + std::to_string(material_index) + " " + slot;
  if (static_cast<size_t>(texture_index) >= model_.textures.size()) {
    return Status::failure(label + " refers to texture " + std::to_string(texture_index) +
                           ", which does not exist (the file has " +
                           std::to_string(model_.textures.size()) + ")");
  }
  const tinygltf::Texture& tex = model_.textures[texture_index];
  if (tex.source < 0) {
    // Typically an image in an extension's format (KHR_texture_basisu, EXT_texture_webp).
    warn("texture " + std::to_string(texture_index) + " has no source image: " + label +
         " ignored");
    return Status::success();
  }
  if (static_cast<size_t>(tex.source) >= model_.images.size()) {
    return Status::failure("texture " + std::to_string(texture_index) + " refers to image " +
                           std::to_string(tex.source) + ", which does not exist (the file has " +
                           std::to_string(model_.images.size()) + ")");
  }
  if (tex.sampler >= 0) {
    if (static_cast<size_t>(tex.sampler) >= samplers_.size()) {
      return Status::failure("texture " + std::to_string(texture_index) + " refers to sampler " +
                             std::to_string(tex.sampler) + ", which does not exist (the file has " +
                             std::to_string(samplers_.size()) + ")");
    }
    ref->sampler = samplers_[tex.sampler];
  } else if (tex.sampler < -1) {
    return Status::failure("texture " + std::to_string(texture_index) + " refers to sampler " +
                           std::to_string(tex.sampler) + ", which does not exist");
  }
  if (texcoord == 0 || texcoord == 1) {
    ref->texcoord = texcoord;
  } else {
    warn(label + " uses TEXCOORD_" + std::to_string(texcoord) +
         ", which tessera does not read: using TEXCOORD_0");
    ref->texcoord = 0;
  }
  int& texture = texture_of_image_[srgb ? 1 : 0][tex.source];
  if (texture < 0) {
    texture = static_cast<int>(pending_textures_.size());
    pending_textures_.push_back({tex.source, srgb});
  }
  ref->texture = texture;
  return Status::success();
}

Status Loader::convertMaterials(Scene* scene) {
  texture_of_image_[0].assign(model_.images.size(), -1);
  texture_of_image_[1].assign(model_.images.size(), -1);
  scene->materials.resize(model_.materials.size());
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const tinygltf::Material& gm = model_.materials[i];
    Material& m = scene->materials[i];
    const std::string label = "material " + std::to_string(i);
    m.name = gm.name;
    const auto& factor = gm.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() != 4 || !allFinite(factor)) {
      return Status::failure(label + " has an invalid baseColorFactor (needs 4 numbers)");
    }
    m.base_color = glm::vec4(static_cast<float>(factor[0]), static_cast<float>(factor[1]),
                             static_cast<float>(factor[2]), static_cast<float>(factor[3]));
    const int material_index = static_cast<int>(i);
    const auto& base = gm.pbrMetallicRoughness.baseColorTexture;
    Status s = textureRef(material_index, "baseColorTexture", base.index, base.texCoord,
                          /*srgb=*/true, &m.base_color_texture);
    if (!s.ok()) return s;
    const auto& normal = gm.normalTexture;
    s = textureRef(material_index, "normalTexture", normal.index, normal.texCoord,
                   /*srgb=*/false, &m.normal_texture);
    if (!s.ok()) return s;
    m.normal_scale = static_cast<float>(normal.scale);
    if (options_.shininess_from_roughness) {
      const auto& mr = gm.pbrMetallicRoughness.metallicRoughnessTexture;
      s = textureRef(material_index, "metallicRoughnessTexture", mr.index, mr.texCoord,
                     /*srgb=*/false, &m.shininess_texture);
      if (!s.ok()) return s;
      m.shininess_channel = 1;  // roughness is G
      m.shininess_bias = 1.0f;
      m.shininess_scale = -static_cast<float>(gm.pbrMetallicRoughness.roughnessFactor);
      if (!std::isfinite(m.shininess_scale)) return Status::failure(label + " has a non-finite roughnessFactor");
    }
    m.double_sided = gm.doubleSided;
    if (gm.alphaMode == "OPAQUE" || gm.alphaMode.empty()) {
      m.alpha_mode = AlphaMode::kOpaque;
    } else if (gm.alphaMode == "MASK") {
      m.alpha_mode = AlphaMode::kMask;
    } else if (gm.alphaMode == "BLEND") {
      m.alpha_mode = AlphaMode::kBlend;
    } else {
      warn(label + " has invalid alphaMode " + quoted(gm.alphaMode) + ": using OPAQUE");
      m.alpha_mode = AlphaMode::kOpaque;
    }
    m.alpha_cutoff = static_cast<float>(gm.alphaCutoff);
    if (!std::isfinite(m.alpha_cutoff) || !std::isfinite(m.normal_scale)) {
      return Status::failure(label + " has a non-finite alphaCutoff or normalTexture.scale");
    }
  }
  return Status::success();
}

Status Loader::decodeImage(int image_index, std::vector<uint8_t>* rgba, int* width,
                           int* height) const {
  const tinygltf::Image& image = model_.images[image_index];
  std::string label = "image " + std::to_string(image_index);
  if (!image.name.empty()) {
    label += " (" + quoted(image.name) + ")";
  } else if (!image.uri.empty() && image.uri.compare(0, 5, "data:") != 0) {
    label += " (" + quoted(image.uri) + ")";
  }
  const uint8_t* bytes = nullptr;
  size_t size = 0;
  if (image.bufferView >= 0) {
    if (static_cast<size_t>(image.bufferView) >= model_.bufferViews.size()) {
      return Status::failure(label + " refers to bufferView " + std::to_string(image.bufferView) +
                             ", which does not exist");
    }
    size = model_.bufferViews[image.bufferView].byteLength;
    Status s = viewBufferRange(image.bufferView, 0, size, label, &bytes);
    if (!s.ok()) return s;
  } else if (static_cast<size_t>(image_index) < image_bytes_.size() &&
             !image_bytes_[image_index].empty()) {
    bytes = image_bytes_[image_index].data();
    size = image_bytes_[image_index].size();
  } else {
    return Status::failure(label + " could not be read" +
                           (image.uri.empty() ? std::string()
                                              : " (is " + quoted(image.uri) + " missing?)"));
  }
  if (size > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return Status::failure(label + " is too large");
  }
  const int len = static_cast<int>(size);
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(bytes, len, &w, &h, &channels)) {
    return Status::failure(label + " could not be decoded (" + stbi_failure_reason() + ")");
  }
  if (w <= 0 || h <= 0 || w > kMaxImageSize || h > kMaxImageSize) {
    return Status::failure(label + " is " + std::to_string(w) + "x" + std::to_string(h) +
                           " pixels (tessera accepts 1.." + std::to_string(kMaxImageSize) + ")");
  }
  // Request RGBA: stb expands grey, grey+alpha and RGB (alpha = max) itself.
  const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (stbi_is_16_bit_from_memory(bytes, len)) {
    stbi_us* data = stbi_load_16_from_memory(bytes, len, &w, &h, &channels, 4);
    if (data == nullptr) {
      return Status::failure(label + " could not be decoded (" + stbi_failure_reason() + ")");
    }
    rgba->resize(pixels * 4);
    for (size_t i = 0; i < pixels * 4; ++i) {
      rgba->data()[i] = static_cast<uint8_t>((static_cast<uint32_t>(data[i]) + 128u) / 257u);
    }
    stbi_image_free(data);
  } else {
    stbi_uc* data = stbi_load_from_memory(bytes, len, &w, &h, &channels, 4);
    if (data == nullptr) {
      return Status::failure(label + " could not be decoded (" + stbi_failure_reason() + ")");
    }
    rgba->assign(data, data + pixels * 4);
    stbi_image_free(data);
  }
  *width = w;
  *height = h;
  return Status::success();
}

Status Loader::makeImageTextures(int image_index, Scene* scene) const {
  std::vector<uint8_t> rgba;
  int w = 0, h = 0;
  Status s = decodeImage(image_index, &rgba, &w, &h);
  if (!s.ok()) return s;
  const tinygltf::Image& image = model_.images[image_index];
  std::string name = image.name;
  if (name.empty() && image.uri.compare(0, 5, "data:") != 0) name = image.uri;
  if (name.empty()) name = "image " + std::to_string(image_index);
  // Decoded once even when it becomes two textures (sRGB colour and linear data).
  for (int srgb = 0; srgb < 2; ++srgb) {
    const int t = texture_of_image_[srgb][image_index];
    if (t < 0) continue;
    s = makeTexture(rgba.data(), w, h, srgb != 0, options_.srgb, name, &scene->textures[t]);
    if (!s.ok()) return Status::failure("image " + std::to_string(image_index) + ": " + s.error);
  }
  return Status::success();
}

Status Loader::makeTextures(Scene* scene) {
  scene->textures.resize(pending_textures_.size());
  std::vector<int> images;  // distinct, in order of first use
  for (const PendingTexture& p : pending_textures_) {
    const int other = texture_of_image_[p.srgb ? 0 : 1][p.image];
    if (other < 0 || other > texture_of_image_[p.srgb ? 1 : 0][p.image]) images.push_back(p.image);
  }
  // Decoding dominates load time for textured files (stb: ~200 ms per 2048^2 PNG/JPEG):
  // one task per image. Each task writes only its own textures; errors are reported in
  // image order, so the message does not depend on scheduling.
  std::vector<Status> results(images.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, images.size(), 1),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        try {
                          results[i] = makeImageTextures(images[i], scene);
                        } catch (const std::bad_alloc&) {
                          results[i] = Status::failure("image " + std::to_string(images[i]) +
                                                       ": out of memory");
                        } catch (const std::exception& e) {
                          results[i] = Status::failure("image " + std::to_string(images[i]) +
                                                       ": " + e.what());
                        }
                      }
                    });
  for (const Status& r : results) {
    if (!r.ok()) return r;
  }
  return Status::success();
}

Status Loader::localMatrix(int node_index, glm::dmat4* m) const {
  const tinygltf::Node& node = model_.nodes[node_index];
  const std::string label = "node " + std::to_string(node_index);
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) {
      return Status::failure(label + " has a matrix of " + std::to_string(node.matrix.size()) +
                             " numbers (needs 16)");
    }
    if (!allFinite(node.matrix)) return Status::failure(label + " has a non-finite matrix");
    *m = glm::make_mat4(node.matrix.data());  // column-major, as glTF
    return Status::success();
  }
  auto check = [&](const std::vector<double>& v, size_t n, const char* name) {
    if (v.empty()) return Status::success();
    if (v.size() != n) {
      return Status::failure(label + " has a " + name + " of " + std::to_string(v.size()) +
                             " numbers (needs " + std::to_string(n) + ")");
    }
    if (!allFinite(v)) return Status::failure(label + " has a non-finite " + name);
    return Status::success();
  };
  Status s = check(node.translation, 3, "translation");
  if (s.ok()) s = check(node.rotation, 4, "rotation");
  if (s.ok()) s = check(node.scale, 3, "scale");
  if (!s.ok()) return s;
  glm::dvec3 t(0.0), sc(1.0);
  if (!node.translation.empty()) t = glm::make_vec3(node.translation.data());
  if (!node.scale.empty()) sc = glm::make_vec3(node.scale.data());
  glm::dmat3 r(1.0);
  if (!node.rotation.empty()) {
    // glTF stores (x, y, z, w); glm's constructor takes (w, x, y, z).
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (len > 0.0) r = glm::mat3_cast(q / len);
  }
  // T * R * S, written out.
  *m = glm::dmat4(glm::dvec4(r[0] * sc.x, 0.0), glm::dvec4(r[1] * sc.y, 0.0),
                  glm::dvec4(r[2] * sc.z, 0.0), glm::dvec4(t, 1.0));
  return Status::success();
}

Status Loader::buildInstances(Scene* scene, std::vector<int>* used_meshes) {
  const size_t node_count = model_.nodes.size();
  // Each node has at most one parent (spec); that, plus no cycles, makes the walk finite.
  std::vector<int> parent(node_count, -1);
  for (size_t i = 0; i < node_count; ++i) {
    const tinygltf::Node& node = model_.nodes[i];
    for (int child : node.children) {
      if (child < 0 || static_cast<size_t>(child) >= node_count) {
        return Status::failure("node " + std::to_string(i) + " has child " +
                               std::to_string(child) + ", which does not exist (the file has " +
                               std::to_string(node_count) + " nodes)");
      }
      if (static_cast<size_t>(child) == i) {
        return Status::failure("node " + std::to_string(i) +
                               " is its own child (a cycle in the node hierarchy)");
      }
      if (parent[child] != -1) {
        return Status::failure("node " + std::to_string(child) + " is a child of both node " +
                               std::to_string(parent[child]) + " and node " + std::to_string(i));
      }
      parent[child] = static_cast<int>(i);
    }
    if (node.mesh < -1 || node.mesh >= static_cast<int>(model_.meshes.size())) {
      return Status::failure("node " + std::to_string(i) + " refers to mesh " +
                             std::to_string(node.mesh) + ", which does not exist (the file has " +
                             std::to_string(model_.meshes.size()) + " meshes)");
    }
  }
  // Cycle check: walk up from every node; 0 = unseen, 1 = on the current path, 2 = reaches a root.
  {
    std::vector<uint8_t> state(node_count, 0);
    std::vector<int> path;
    for (size_t start = 0; start < node_count; ++start) {
      path.clear();
      int n = static_cast<int>(start);
      while (n != -1 && state[n] == 0) {
        state[n] = 1;
        path.push_back(n);
        n = parent[n];
      }
      if (n != -1 && state[n] == 1) {
        return Status::failure("the node hierarchy has a cycle through node " + std::to_string(n));
      }
      for (int p : path) state[p] = 2;
    }
  }

  std::vector<int> roots;
  if (!model_.scenes.empty()) {
    int scene_index = model_.defaultScene;
    if (scene_index < -1 || scene_index >= static_cast<int>(model_.scenes.size())) {
      return Status::failure("the default scene " + std::to_string(scene_index) +
                             " does not exist (the file has " +
                             std::to_string(model_.scenes.size()) + " scenes)");
    }
    if (scene_index == -1) scene_index = 0;
    for (int n : model_.scenes[scene_index].nodes) {
      if (n < 0 || static_cast<size_t>(n) >= node_count) {
        return Status::failure("scene " + std::to_string(scene_index) + " refers to node " +
                               std::to_string(n) + ", which does not exist (the file has " +
                               std::to_string(node_count) + " nodes)");
      }
      roots.push_back(n);
    }
  } else {
    if (model_.defaultScene >= 0) {
      return Status::failure("the default scene " + std::to_string(model_.defaultScene) +
                             " does not exist (the file has no scenes)");
    }
    for (size_t i = 0; i < node_count; ++i) {
      if (parent[i] == -1) roots.push_back(static_cast<int>(i));
    }
  }

  std::vector<glm::dmat4> local(node_count);
  std::vector<uint8_t> local_done(node_count, 0);
  std::vector<uint8_t> mesh_used(model_.meshes.size(), 0);
  struct Item {
    int node;
    glm::dmat4 parent_world;
  };
  std::vector<Item> stack;
  for (int root : roots) {
    stack.push_back({root, glm::dmat4(1.0)});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      if (!local_done[item.node]) {
        Status s = localMatrix(item.node, &local[item.node]);
        if (!s.ok()) return s;
        local_done[item.node] = 1;
      }
      const glm::dmat4 world = item.parent_world * local[item.node];
      const tinygltf::Node& node = model_.nodes[item.node];
      if (node.mesh >= 0) {
        Instance inst;
        inst.mesh = node.mesh;  // glTF index for now; remapped below
        inst.world = glm::mat4(world);
        scene->instances.push_back(inst);
        mesh_used[node.mesh] = 1;
      }
      // Reverse push: children are visited in file order (pre-order DFS).
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
        stack.push_back({*it, world});
      }
    }
  }
  used_meshes->clear();
  for (size_t i = 0; i < mesh_used.size(); ++i) {
    if (mesh_used[i]) used_meshes->push_back(static_cast<int>(i));
  }
  return Status::success();
}

Status Loader::run(Scene* scene) {
  if (!model_.cameras.empty()) warn("cameras are ignored");
  if (!model_.animations.empty()) warn("animations are ignored");
  bool skinned = !model_.skins.empty();
  for (const auto& node : model_.nodes) skinned = skinned || node.skin >= 0;
  if (skinned) warn("skins are ignored");

  std::vector<int> used_meshes;
  Status s = buildInstances(scene, &used_meshes);
  if (!s.ok()) return s;

  // Only the meshes the scene draws are converted, each once, in file order.
  std::vector<int> mesh_map(model_.meshes.size(), -1);
  scene->meshes.resize(used_meshes.size());
  for (size_t i = 0; i < used_meshes.size(); ++i) {
    s = convertMesh(used_meshes[i], &scene->meshes[i]);
    if (!s.ok()) return s;
    mesh_map[used_meshes[i]] = static_cast<int>(i);
  }
  for (Instance& inst : scene->instances) inst.mesh = mesh_map[inst.mesh];

  s = convertSamplers();
  if (!s.ok()) return s;
  s = convertMaterials(scene);
  if (!s.ok()) return s;
  return makeTextures(scene);
}

Status loadImpl(const std::string& path, const GltfLoadOptions& options, Scene* scene,
                std::vector<std::string>* warnings) {
  const std::string prefix = path + ": ";
  auto fail = [&](const std::string& what) { return Status::failure(prefix + what); };

  std::vector<uint8_t> file;
  Status s = readWholeFile(path, &file);
  if (!s.ok()) return fail(s.error);

  // GLB by its magic, whatever the extension says.
  const bool binary = file.size() >= 4 && std::memcmp(file.data(), "glTF", 4) == 0;
  const char* json_text = reinterpret_cast<const char*>(file.data());
  size_t json_size = file.size();
  if (binary) {
    if (file.size() < 20) return fail("truncated GLB (" + std::to_string(file.size()) + " bytes)");
    uint32_t version = 0, length = 0, chunk_length = 0, chunk_type = 0;
    std::memcpy(&version, file.data() + 4, 4);
    std::memcpy(&length, file.data() + 8, 4);
    std::memcpy(&chunk_length, file.data() + 12, 4);
    std::memcpy(&chunk_type, file.data() + 16, 4);
    if (version != 2) return fail("GLB container version " + std::to_string(version) + " is not 2");
    if (length > file.size()) {
      return fail("truncated GLB: the header says " + std::to_string(length) +
                  " bytes, the file has " + std::to_string(file.size()));
    }
    if (chunk_type != 0x4E4F534Au) return fail("invalid GLB: the first chunk is not JSON");
    if (uint64_t(chunk_length) + 20 > length) {
      return fail("truncated GLB: the JSON chunk (" + std::to_string(chunk_length) +
                  " bytes) runs past the end of the file");
    }
    json_text += 20;
    json_size = chunk_length;
  } else {
    size_t i = 0;
    if (file.size() >= 3 && file[0] == 0xEF && file[1] == 0xBB && file[2] == 0xBF) i = 3;  // BOM
    while (i < file.size() && std::isspace(file[i])) ++i;
    if (i == file.size() || file[i] != '{') {
      return fail("not a glTF file (neither a JSON object nor a GLB container)");
    }
  }
  s = checkJson(json_text, json_size, warnings, prefix);
  if (!s.ok()) return fail(s.error);

  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  std::vector<std::vector<uint8_t>> image_bytes;
  gltf.SetImageLoader(&keepImageBytes, &image_bytes);
  std::string err, warn;
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  const bool ok =
      binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, file.data(),
                                         static_cast<unsigned int>(file.size()), base_dir)
             : gltf.LoadASCIIFromString(&model, &err, &warn, json_text,
                                        static_cast<unsigned int>(json_size), base_dir);
  appendLines(warn, prefix, warnings);
  if (!ok) return fail(err.empty() ? "tinygltf could not parse the file" : joinLines(err));
  appendLines(err, prefix, warnings);  // non-fatal complaints
  std::vector<uint8_t>().swap(file);   // the model holds its own copy of the buffers

  Loader loader(model, image_bytes, options, prefix, warnings);
  s = loader.run(scene);
  if (!s.ok()) return fail(s.error);
  return Status::success();
}

}  // namespace

Status loadGltf(const std::string& path, const GltfLoadOptions& options, Scene* out,
                std::vector<std::string>* warnings) {
  if (out == nullptr) return Status::failure(path + ": no output scene given");
  *out = Scene{};
  std::vector<std::string> local_warnings;
  Status status;
  try {
    Scene scene;
    status = loadImpl(path, options, &scene, &local_warnings);
    if (status.ok()) *out = std::move(scene);
  } catch (const std::bad_alloc&) {
    status = Status::failure(path + ": out of memory");
  } catch (const std::exception& e) {
    status = Status::failure(path + ": " + e.what());
  } catch (...) {
    status = Status::failure(path + ": unknown error");
  }
  if (!status.ok()) *out = Scene{};
  if (warnings != nullptr) {
    warnings->insert(warnings->end(), std::make_move_iterator(local_warnings.begin()),
                     std::make_move_iterator(local_warnings.end()));
  }
  return status;
}

}  // namespace tessera
