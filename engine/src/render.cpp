// render(): validation, frame preparation and the choice of path and instruction set.
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <utility>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include <hwy/targets.h>

#include "context.h"
#include "pipeline.h"

namespace tessera {
namespace {

struct IsaInfo {
  Isa isa;
  const char* name;
  int64_t target;  // HWY_* bit
};

constexpr IsaInfo kIsas[] = {
    {Isa::kAvx3Dl, "avx3_dl", HWY_AVX3_DL}, {Isa::kAvx3, "avx3", HWY_AVX3},
    {Isa::kAvx2, "avx2", HWY_AVX2},         {Isa::kSse4, "sse4", HWY_SSE4},
    {Isa::kSsse3, "ssse3", HWY_SSSE3},      {Isa::kScalar, "scalar", HWY_SCALAR},
    {Isa::kEmu128, "emu128", HWY_EMU128},
};

const IsaInfo* infoOf(Isa isa) {
  for (const IsaInfo& i : kIsas)
    if (i.isa == isa) return &i;
  return nullptr;
}

Isa isaOfTarget(int64_t target) {
  for (const IsaInfo& i : kIsas)
    if (i.target == target) return i.isa;
  return Isa::kBest;
}

Status chooseKernels(Isa isa, const simd::Kernels** out) {
  if (isa == Isa::kBest) {
    *out = &simd::bestKernels();
    return {};
  }
  const IsaInfo* info = infoOf(isa);
  *out = simd::kernelsFor(info->target);
  if (*out) return {};
  bool compiled = false;
  for (int64_t t : simd::compiledTargets()) compiled |= t == info->target;
  std::string have;
  for (Isa a : availableIsas()) have += std::string(have.empty() ? "" : ", ") + isaName(a);
  return Status::failure(std::string("instruction set ") + info->name +
                         (compiled ? " is not supported by this CPU" : " is not compiled into this build") +
                         " (available: " + have + ")");
}

}  // namespace

const char* isaName(Isa isa) {
  const IsaInfo* info = infoOf(isa);
  return info ? info->name : "best";
}

bool parseIsa(const char* name, Isa* out) {
  if (!std::strcmp(name, "best")) {
    *out = Isa::kBest;
    return true;
  }
  for (const IsaInfo& i : kIsas)
    if (!std::strcmp(name, i.name)) {
      *out = i.isa;
      return true;
    }
  return false;
}

std::vector<Isa> availableIsas() {
  std::vector<Isa> r;
  for (int64_t t : simd::availableTargets()) r.push_back(isaOfTarget(t));
  return r;
}

FrameMemory::FrameMemory(size_t bytes) : size_(bytes) {
  if (!bytes) return;
  constexpr size_t kHugePage = size_t(2) << 20;
  const size_t align = bytes >= kHugePage ? kHugePage : 64;
  const size_t rounded = (bytes + align - 1) / align * align;  // aligned_alloc wants a multiple
  void* p = std::aligned_alloc(align, rounded);
  if (!p) throw std::bad_alloc();
#ifdef __linux__
  if (align == kHugePage) madvise(p, rounded, MADV_HUGEPAGE);  // advice only
#endif
  std::memset(p, 0, bytes);
  data_ = static_cast<uint8_t*>(p);
}
FrameMemory::~FrameMemory() { free(data_); }
void FrameMemory::free(uint8_t* released) { std::free(released); }
FrameMemory::FrameMemory(FrameMemory&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}
FrameMemory& FrameMemory::operator=(FrameMemory&& other) noexcept {
  if (this != &other) {
    free(data_);
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
  }
  return *this;
}

Status render(const Scene& scene, const Camera& camera, const RenderOptions& options,
              const FramebufferView& fb, RenderStats* stats) {
  // One context per calling thread: concurrent calls never share scratch memory.
  static thread_local pipeline::RenderContext context;
  return context.render(scene, camera, options, fb, stats);
}

namespace pipeline {

struct ContextMemory {
  explicit ContextMemory(const Allocator& a) : allocator(a), reference(&allocator) {}
  Allocator allocator;  // the scratch vectors point at this copy
  Frame frame;
  std::vector<Draw> draws;
  ReferenceScratch reference;
  FastArenaPtr fast;  // made on the first fast frame
};

RenderContext::RenderContext(const Allocator& allocator)
    : memory_(std::make_unique<ContextMemory>(allocator)) {}
RenderContext::~RenderContext() = default;

size_t RenderContext::memoryBytes() const {
  return memory_->reference.bytes() + (memory_->fast ? fastArenaBytes(*memory_->fast) : 0);
}

void RenderContext::release() {
  const Allocator allocator = memory_->allocator;
  memory_.reset();
  memory_ = std::make_unique<ContextMemory>(allocator);
}

Status RenderContext::render(const Scene& scene, const Camera& camera, const RenderOptions& options,
                             const FramebufferView& fb, RenderStats* stats) {
  try {
    Stopwatch clock;
    const auto start = std::chrono::steady_clock::now();
    const int ts = options.tile_size;
    if (ts < 8 || ts > 256 || (ts & (ts - 1)))
      return Status::failure("tile size " + std::to_string(ts) + " is not a power of two in 8..256");
    if (options.threads < 0 || options.threads > 1024)
      return Status::failure("threads " + std::to_string(options.threads) + " is outside 0..1024");
    const simd::Kernels* kernels = nullptr;
    if (options.path == RenderPath::kFast) {
      Status s = chooseKernels(options.isa, &kernels);
      if (!s.ok()) return s;
    }
    ContextMemory& m = *memory_;
    // The fast path checks the vertex indices itself, in parallel.
    Status s = prepareFrame(scene, camera, options, fb, &m.frame, &m.draws, kernels == nullptr);
    // Another error may come after a bad index in submission order: then the first error is
    // the full check's.
    if (!s.ok() && kernels) s = prepareFrame(scene, camera, options, fb, &m.frame, &m.draws);
    if (!s.ok()) return s;
    RenderStats local;
    local.path = options.path;
    local.stages.prepare_ms = clock.lap();
    if (kernels) {
      local.isa = isaOfTarget(kernels->target);
      if (!m.fast) m.fast = makeFastArena(&m.allocator);
      s = renderFast(*m.fast, scene, m.frame, m.draws, options, fb, *kernels, &local);
      if (!s.ok()) return s;
    } else {
      renderReference(m.reference, scene, m.frame, m.draws, options, fb, &local);
    }
    local.memory_bytes = memoryBytes();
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

}  // namespace pipeline
}  // namespace tessera
