// Kernel and whole-frame benchmarks, per instruction set, against the scalar twins and the
// reference renderer. Frames run on one thread except Frame/<scene>/fast/best/threads:N (every
// hardware thread); labels name the path, the Highway target and the thread count that ran;
// the context lists the CPU model and the instruction sets this build and CPU have.
//
//   Kernel/<pow|log2|exp2>/<TARGET>   the array kernels of simd::Kernels, 4096 floats (L1)
//   Kernel/<pow|log2|exp2>/twin       the scalar twins detPow / detLog2 / detExp2, same data
//   Frame/<scene>/reference/scalar    the naive reference renderer, 1920x1080
//   Frame/<scene>/fast/<isa>          the fast path forced to one instruction set, 1 thread
//   Frame/<scene>/fast/best/threads:N the fast path on all N hardware threads
//
// Frame times are real (wall-clock) time per frame.
// Frames use the llvmpipe peer's conventions: auto camera (frameScene), one white light at
// the eye, phong, forced samplers (REPEAT + trilinear), no culling, linear colour. Scenes:
// sphere64, sphere512, grid1000 (procedural) and the shared assets Duck, DamagedHelmet,
// StanfordBunny, Buggy, Avocado, BoxTextured when present (else the benchmark reports an
// error saying so). Scenes load once, on first use, so a filtered run loads only its own.
//
//   build/bench/tessera-bench --benchmark_min_time=1
//   build/bench/tessera-bench --benchmark_filter='Frame/Duck/'
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "tessera/gltf.h"
#include "tessera/render.h"
#include "tessera/simd/detmath.h"
#include "tessera/simd/dispatch.h"

namespace {

std::string cpuName() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string availableIsaList() {
  std::string s;
  for (tessera::Isa isa : tessera::availableIsas()) s += std::string(s.empty() ? "" : ",") + tessera::isaName(isa);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Kernels

constexpr size_t kKernelCount = 4096;  // 16 KiB in, 16 KiB out: L1-resident

enum class MathKernel { kPow, kLog2, kExp2 };
const char* mathName(MathKernel k) { return k == MathKernel::kPow ? "pow" : k == MathKernel::kLog2 ? "log2" : "exp2"; }
constexpr float kPowExponent = 32.0f;  // the default shininess

std::vector<float> kernelInput(MathKernel k) {
  std::mt19937 rng(42);
  std::vector<float> x(kKernelCount);
  for (float& v : x) {
    const float unit = float(rng() >> 8) * (1.0f / 16777216.0f);
    v = k == MathKernel::kPow ? unit : k == MathKernel::kLog2 ? 1e-3f + unit * 1e4f : -20.0f + 40.0f * unit;
  }
  return x;
}

// The scalar twins as a loop the compiler may not merge into the caller.
__attribute__((noinline)) void twinArray(MathKernel k, const float* x, float* out, size_t n) {
  switch (k) {
    case MathKernel::kPow:
      for (size_t i = 0; i < n; ++i) out[i] = tessera::simd::detPow(x[i], kPowExponent);
      break;
    case MathKernel::kLog2:
      for (size_t i = 0; i < n; ++i) out[i] = tessera::simd::detLog2(x[i]);
      break;
    case MathKernel::kExp2:
      for (size_t i = 0; i < n; ++i) out[i] = tessera::simd::detExp2(x[i]);
      break;
  }
}

// kernels == null: the scalar twin.
void kernelBenchmark(benchmark::State& state, MathKernel k, const tessera::simd::Kernels* kernels) {
  const std::vector<float> x = kernelInput(k);
  std::vector<float> out(x.size());
  for (auto _ : state) {
    if (!kernels) {
      twinArray(k, x.data(), out.data(), x.size());
    } else if (k == MathKernel::kPow) {
      kernels->pow_array(x.data(), kPowExponent, out.data(), x.size());
    } else if (k == MathKernel::kLog2) {
      kernels->log2_array(x.data(), out.data(), x.size());
    } else {
      kernels->exp2_array(x.data(), out.data(), x.size());
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(x.size()));
  state.SetLabel(std::string("target=") + (kernels ? kernels->name : "twin(baseline scalar)") + " threads=1");
}

// ---------------------------------------------------------------------------------------------
// Frames

struct SceneCase {
  const char* name;
  std::function<bool(tessera::Scene*, std::string*)> make;
};

bool loadAsset(const char* relative, tessera::Scene* scene, std::string* why) {
  const std::string path = std::string(TESSERA_SHARED_DIR) + "/assets/" + relative;
  if (!std::filesystem::exists(path)) {
    *why = "asset not present: " + path;
    return false;
  }
  tessera::GltfLoadOptions o;
  o.srgb = false;  // the frames are rendered in linear colour
  const tessera::Status s = tessera::loadGltf(path, o, scene);
  if (!s.ok()) *why = s.error;
  return s.ok();
}

// A scene built on first use and shared by every benchmark of it.
struct LazyScene {
  std::function<bool(tessera::Scene*, std::string*)> make;
  int state = 0;  // 0 = not yet, 1 = ready, -1 = unavailable
  std::string why;
  tessera::Scene scene;
  tessera::Camera camera;

  bool get() {
    if (state == 0) {
      state = make(&scene, &why) ? 1 : -1;
      if (state == 1) {
        camera = tessera::frameScene(scene);
        scene.lights.clear();
        tessera::Light eye;  // white, at the eye, no attenuation
        eye.position = camera.eye;
        scene.lights.push_back(eye);
      }
    }
    return state == 1;
  }
};

void frameBenchmark(benchmark::State& state, LazyScene* lazy, tessera::RenderPath path, tessera::Isa isa,
                    int threads) {
  if (!lazy->get()) {
    state.SkipWithError(lazy->why.c_str());
    return;
  }
  constexpr int kWidth = 1920, kHeight = 1080;
  tessera::RenderOptions o;
  o.shading = tessera::Shading::kPhong;
  o.cull = tessera::CullMode::kNone;
  o.force_repeat_trilinear = true;
  o.srgb = false;
  o.path = path;
  o.isa = isa;
  o.threads = threads;
  std::vector<uint8_t> color(size_t(kWidth) * kHeight * 4);
  tessera::FramebufferView fb;
  fb.color = color.data();
  fb.width = kWidth;
  fb.height = kHeight;
  fb.row_stride = size_t(kWidth) * 4;
  tessera::RenderStats stats;
  // One untimed frame first: loads textures into cache, sizes the renderer's scratch memory.
  const tessera::Status warm = tessera::render(lazy->scene, lazy->camera, o, fb, &stats);
  if (!warm.ok()) {
    state.SkipWithError(warm.error.c_str());
    return;
  }
  for (auto _ : state) {
    const tessera::Status s = tessera::render(lazy->scene, lazy->camera, o, fb, &stats);
    if (!s.ok()) {
      state.SkipWithError(s.error.c_str());
      return;
    }
    benchmark::DoNotOptimize(color.data());
  }
  state.counters["triangles"] = double(stats.triangles_in);
  state.counters["pixels_shaded"] = double(stats.pixels_shaded);
  state.counters["triangles/s"] =
      benchmark::Counter(double(stats.triangles_in), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pixels/s"] =
      benchmark::Counter(double(kWidth) * kHeight, benchmark::Counter::kIsIterationInvariantRate);
  const bool fast = path == tessera::RenderPath::kFast;
  // The Highway name of the target that ran, from the stats the renderer filled in.
  std::string target = "scalar";
  if (fast) {
    target = tessera::isaName(stats.isa);
    for (int64_t t : tessera::simd::availableTargets()) {
      std::string n = tessera::simd::targetName(t);
      for (char& c : n) c = char(std::tolower(static_cast<unsigned char>(c)));
      if (n == tessera::isaName(stats.isa)) target = tessera::simd::targetName(t);
    }
  }
  state.SetLabel(std::string("path=") + (fast ? "fast" : "reference") + " target=" + target +
                 " threads=" + std::to_string(stats.threads));
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu", cpuName());
  benchmark::AddCustomContext("available_isas", availableIsaList());
  benchmark::AddCustomContext("hardware_threads", std::to_string(std::thread::hardware_concurrency()));

  using tessera::simd::Kernels;
  for (MathKernel k : {MathKernel::kPow, MathKernel::kLog2, MathKernel::kExp2}) {
    for (int64_t t : tessera::simd::availableTargets()) {
      const Kernels* kernels = tessera::simd::kernelsFor(t);
      const std::string name = std::string("Kernel/") + mathName(k) + "/" + tessera::simd::targetName(t);
      benchmark::RegisterBenchmark(name.c_str(), [k, kernels](benchmark::State& s) { kernelBenchmark(s, k, kernels); });
    }
    const std::string twin = std::string("Kernel/") + mathName(k) + "/twin";
    benchmark::RegisterBenchmark(twin.c_str(), [k](benchmark::State& s) { kernelBenchmark(s, k, nullptr); });
  }

  const SceneCase cases[] = {
      {"sphere64", [](tessera::Scene* s, std::string*) { *s = tessera::makePeerSphere(64, false); return true; }},
      {"sphere512", [](tessera::Scene* s, std::string*) { *s = tessera::makePeerSphere(512, false); return true; }},
      {"grid1000", [](tessera::Scene* s, std::string*) { *s = tessera::makePeerGrid(1000, false); return true; }},
      {"Duck", [](tessera::Scene* s, std::string* w) { return loadAsset("Duck/glTF-Binary/Duck.glb", s, w); }},
      {"DamagedHelmet",
       [](tessera::Scene* s, std::string* w) { return loadAsset("DamagedHelmet/glTF-Binary/DamagedHelmet.glb", s, w); }},
      {"StanfordBunny",
       [](tessera::Scene* s, std::string* w) { return loadAsset("StanfordBunny/glTF/StanfordBunny.gltf", s, w); }},
      {"Buggy",
       [](tessera::Scene* s, std::string* w) { return loadAsset("Buggy/glTF-derived-from-Draco/Buggy.gltf", s, w); }},
      {"Avocado", [](tessera::Scene* s, std::string* w) { return loadAsset("Avocado/glTF/Avocado.gltf", s, w); }},
      {"BoxTextured",
       [](tessera::Scene* s, std::string* w) { return loadAsset("BoxTextured/glTF-Binary/BoxTextured.glb", s, w); }},
  };
  std::vector<std::unique_ptr<LazyScene>> scenes;
  for (const SceneCase& c : cases) {
    scenes.push_back(std::make_unique<LazyScene>());
    LazyScene* lazy = scenes.back().get();
    lazy->make = c.make;
    const std::string base = std::string("Frame/") + c.name + "/";
    benchmark::RegisterBenchmark((base + "reference/scalar").c_str(), [lazy](benchmark::State& s) {
      frameBenchmark(s, lazy, tessera::RenderPath::kReference, tessera::Isa::kBest, 1);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
    for (tessera::Isa isa : tessera::availableIsas())
      benchmark::RegisterBenchmark((base + "fast/" + tessera::isaName(isa)).c_str(), [lazy, isa](benchmark::State& s) {
        frameBenchmark(s, lazy, tessera::RenderPath::kFast, isa, 1);
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    // The best instruction set on every hardware thread (real time: the work is spread).
    const int all = int(std::max(1u, std::thread::hardware_concurrency()));
    benchmark::RegisterBenchmark((base + "fast/best/threads:" + std::to_string(all)).c_str(), [lazy, all](benchmark::State& s) {
      frameBenchmark(s, lazy, tessera::RenderPath::kFast, tessera::Isa::kBest, all);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
  }

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
