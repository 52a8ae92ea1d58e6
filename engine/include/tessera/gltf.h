// Loading glTF 2.0 files (.gltf with external or base64 data, .glb) into a Scene.
//
// What is read: the default scene (else scene 0), the node hierarchy (matrix or T*R*S),
// meshes reused by several nodes (one Instance each); primitive modes TRIANGLES,
// TRIANGLE_STRIP and TRIANGLE_FAN (points and lines are skipped with a warning); u8/u16/u32
// or no indices; interleaved buffers; normalized integer attributes; POSITION, NORMAL,
// TANGENT, TEXCOORD_0/1, COLOR_0; baseColorFactor / baseColorTexture with its sampler,
// doubleSided, alphaMode / alphaCutoff, normalTexture with its scale, and (on request)
// metallicRoughnessTexture with roughnessFactor as a shininess map. Primitives without
// normals get generateNormals() with the crease angle of the options; normal-mapped ones
// without TANGENT get generateTangents().
// What is not: cameras, lights (KHR_lights_punctual), animation, skins, morph targets.
// A file that requires an extension tessera does not implement fails, naming it.
#pragma once

#include <string>
#include <vector>

#include "tessera/scene.h"

namespace tessera {

struct GltfLoadOptions {
  float crease_degrees = 60.0f;  // for primitives without normals
  // Colour mode the scene will be rendered in: decides how sRGB mip chains are averaged
  // (Texture::mips_in_linear_light). Match RenderOptions::srgb.
  bool srgb = true;
  // Phong shininess from glTF's roughness: each material's metallicRoughnessTexture becomes
  // its shininess map (Material::shininess_texture: channel G, bias 1, scale
  // -roughnessFactor), so that the exponent falls from `shininess` where the surface is
  // smooth to 0 where it is fully rough. false: no shininess maps (the llvmpipe peer's rule).
  bool shininess_from_roughness = false;
};

// Loads `path` into *out (replacing its contents). Warnings (skipped primitives, ignored
// features) are appended to *warnings when non-null. On error *out is left empty and the
// message names the file and what is wrong. Never throws.
TESSERA_API Status loadGltf(const std::string& path, const GltfLoadOptions& options, Scene* out,
                std::vector<std::string>* warnings = nullptr);

}  // namespace tessera
