// render(): validation, frame preparation and the choice of path.
#include <chrono>
#include <exception>

#include "pipeline.h"

namespace tessera {

Status render(const Scene& scene, const Camera& camera, const RenderOptions& options,
              const FramebufferView& fb, RenderStats* stats) {
  try {
    const auto start = std::chrono::steady_clock::now();
    pipeline::Frame frame;
    std::vector<pipeline::Draw> draws;
    Status s = pipeline::prepareFrame(scene, camera, options, fb, &frame, &draws);
    if (!s.ok()) return s;
    RenderStats local;
    pipeline::renderReference(scene, frame, draws, options, fb, &local);
    local.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (stats) *stats = local;
    return Status::success();
  } catch (const std::bad_alloc&) {
    return Status::failure("render: out of memory");
  } catch (const std::exception& e) {
    return Status::failure(std::string("render: ") + e.what());
  }
}

}  // namespace tessera
