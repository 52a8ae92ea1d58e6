/* The scene both samples draw, as plain C arrays (valid C and C++): a cube on a checkered
 * floor, lit by a point light and a directional light. embed.c and embed.cpp build the same
 * scene from these through the C ABI and the C++ API, so their images are identical. */
#ifndef TESSERA_EMBED_SCENE_DATA_H_
#define TESSERA_EMBED_SCENE_DATA_H_

#include <stdint.h>

enum { kWidth = 640, kHeight = 480, kChecker = 64 };

/* Unit cube standing on the floor. 8 shared corners: tessera generates the normals and splits
 * the corners on the hard edges (crease angle 60 degrees). Counter-clockwise = outside. */
static const float kCubePositions[8 * 3] = {
    -0.5f, 0, -0.5f, 0.5f, 0, -0.5f, -0.5f, 1, -0.5f, 0.5f, 1, -0.5f,
    -0.5f, 0, 0.5f,  0.5f, 0, 0.5f,  -0.5f, 1, 0.5f,  0.5f, 1, 0.5f};
static const uint32_t kCubeIndices[36] = {4, 5, 7, 4, 7, 6, 1, 0, 2, 1, 2, 3, 5, 1, 3, 5, 3, 7,
                                          0, 4, 6, 0, 6, 2, 6, 7, 3, 6, 3, 2, 0, 1, 5, 0, 5, 4};
static const float kCubeColor[4] = {0.8f, 0.3f, 0.2f, 1.0f};

/* The floor, interleaved: position xyz, normal xyz, uv (32 bytes per vertex). */
static const float kFloor[4 * 8] = {-3, 0, 3, 0, 1, 0, 0, 0, 3,  0, 3,  0, 1, 0, 3, 0,
                                    3,  0, -3, 0, 1, 0, 3, 3, -3, 0, -3, 0, 1, 0, 0, 3};
static const uint32_t kFloorIndices[6] = {0, 1, 2, 0, 2, 3};

/* A kChecker x kChecker RGBA8 checkerboard of 8-texel squares (sRGB colour). */
static void makeChecker(uint8_t* rgba) {
  for (int y = 0; y < kChecker; ++y)
    for (int x = 0; x < kChecker; ++x) {
      const uint8_t v = ((x / 8 + y / 8) & 1) ? 200 : 60;
      uint8_t* p = rgba + 4 * (y * kChecker + x);
      p[0] = v, p[1] = v, p[2] = (uint8_t)(v + 20), p[3] = 255;
    }
}

static const float kEye[3] = {2.5f, 2.0f, 3.5f}, kTarget[3] = {0.0f, 0.4f, 0.0f};
static const float kPointLight[3] = {3.0f, 4.0f, 2.0f};
static const float kSunDirection[3] = {-1.0f, 2.0f, 1.0f}, kSunColor[3] = {0.3f, 0.3f, 0.35f};

#endif
