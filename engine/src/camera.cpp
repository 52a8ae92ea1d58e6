// Auto-framing: the llvmpipe peer's camera convention, so both renderers see the same view.
#include <cmath>

#include "tessera/scene.h"

namespace tessera {

Camera frameScene(const Scene& scene, float fovy_degrees) {
  glm::vec3 lo(0.0f), hi(0.0f);
  sceneBounds(scene, &lo, &hi);
  const glm::vec3 centre = 0.5f * (lo + hi);
  float radius = 0.5f * glm::length(hi - lo);
  if (!(radius > 0.0f)) radius = 1.0f;
  const float dist = radius / std::sin(0.5f * glm::radians(fovy_degrees));
  Camera c;
  c.target = centre;
  c.eye = centre + glm::vec3(0.0f, 0.0f, dist);
  c.up = glm::vec3(0.0f, 1.0f, 0.0f);
  c.fovy_degrees = fovy_degrees;
  c.znear = dist / 100.0f;
  c.zfar = dist * 10.0f;
  return c;
}

}  // namespace tessera
