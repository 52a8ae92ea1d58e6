// A render context: the scratch memory and worker threads that a sequence of frames reuses,
// so that steady rendering allocates nothing. tessera::render() keeps one per calling
// thread; an embedding application's renderer owns one. One frame at a time per context.
#pragma once

#include <memory>

#include "tessera/render.h"

namespace tessera::pipeline {

struct ContextMemory;

class RenderContext {
 public:
  // `allocator` serves every scratch buffer of this context (copied; its user pointer must
  // stay valid while the context lives).
  explicit RenderContext(const Allocator& allocator = Allocator{});
  ~RenderContext();
  RenderContext(const RenderContext&) = delete;
  RenderContext& operator=(const RenderContext&) = delete;

  // tessera::render() with this context's memory: the same contract and the same bytes.
  Status render(const Scene& scene, const Camera& camera, const RenderOptions& options,
                const FramebufferView& fb, RenderStats* stats);

  // Bytes of scratch memory held now (kept for the next frame).
  size_t memoryBytes() const;
  // Frees the scratch memory and the worker threads; the next frame allocates them again.
  void release();

 private:
  std::unique_ptr<ContextMemory> memory_;
};

}  // namespace tessera::pipeline
