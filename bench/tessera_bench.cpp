// Kernel and whole-frame benchmarks (Google Benchmark). Times are real (wall-clock) time;
// frames report milliseconds per frame.
//
//   Kernel/<pow|log2|exp2>/<TARGET>               the array kernels of simd::Kernels, 4096 floats (L1)
//   Kernel/<pow|log2|exp2>/twin                   the scalar twins detPow / detLog2 / detExp2, same data
//   Frame/<scene>/<W>x<H>/reference/scalar        the naive reference renderer, 1 thread
//   Frame/<scene>/<W>x<H>/fast/<isa>              the fast path forced to one instruction set, 1 thread
//   Frame/<scene>/<W>x<H>/fast/best/threads:<N>   the fast path, best instruction set, N threads
// (Google Benchmark appends /real_time to every name.)
//
// Scenes: sphere64, sphere512, grid1000 (procedural, the peer's) and the shared assets Duck,
// DamagedHelmet, StanfordBunny, Buggy, Avocado, BoxTextured (a missing asset makes its
// benchmarks report an error saying so). Sizes: 640x480, 1920x1080, 3840x2160. Threads: 1, 2,
// 4, ... up to the hardware threads, and the hardware thread count. Two flags of our own,
// removed before Google Benchmark parses the rest, change those lists:
//   --frame_sizes=WxH[,WxH...]   --frame_threads=N[,N...]
//
// Frames use the llvmpipe peer's conventions: auto camera (frameScene), one white light at the
// eye, phong, forced samplers (REPEAT + trilinear), no culling, linear colour. A scene loads on
// first use and the previous scene is dropped then, so a filtered run loads only its own and
// the peak RSS counter is not the sum of every scene.
//
// Without --benchmark_filter only the default set runs (a few minutes): the kernels and, at
// 1920x1080, the reference and fast/best on every thread count. --benchmark_filter=. runs
// (or, with --benchmark_list_tests, lists) everything.
//
// Counters of the Frame benchmarks, per frame (averaged over the timed frames):
//   triangles, pixels_shaded, tiles_touched   from tessera::RenderStats
//   triangles/s, pixels/s                     triangles submitted and framebuffer pixels per second
//   prepare_ms geometry_ms setup_ms raster_ms resolve_ms   RenderStats::stages
//   setup_ns_per_triangle                     setup_ms x threads / triangles: the front end
//                                             after the vertex stage (clip, cull, set-up,
//                                             binning), per submitted triangle per core
//                                             (on N threads an upper bound: wall x N)
//   engine_ms                                 RenderStats::milliseconds (render()'s own clock)
//   memory_bytes                              scratch memory the renderer holds after the frame
//   peak_rss_bytes                            getrusage ru_maxrss: the process's high-water mark
//   threads                                   threads that ran the frame
// Neither memory counter shrinks within a process (the calling thread's arena keeps its
// largest size), so in a run of several scenes they show the largest case so far: for one
// case's own numbers, filter to that case. The console prints small values with SI prefixes
// (geometry_ms=2.1m is 0.0021 ms); the JSON output has plain numbers.
//
//   build/bench/tessera-bench                                      # the default set
//   build/bench/tessera-bench --benchmark_filter='Frame/Duck/' --benchmark_min_time=1
//   build/bench/tessera-bench --benchmark_filter='Frame/.*/fast/best/' --benchmark_repetitions=3
//       --benchmark_out=frames.json --benchmark_out_format=json    (one line; JSON for tools/bench-report.py)
#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// A scene built on first use. Only one is held at a time: benchmarks run scene by scene, and
// keeping every scene (grid1000 and Buggy are hundreds of MB) would swamp the RSS counter.
struct LazyScene {
  std::function<bool(tessera::Scene*, std::string*)> make;
  int state = 0;  // 0 = not loaded, 1 = ready, -1 = unavailable (not retried)
  std::string why;
  tessera::Scene scene;
  tessera::Camera camera;

  static LazyScene*& current() {
    static LazyScene* c = nullptr;
    return c;
  }

  void release() {
    if (state == 1) {
      scene = tessera::Scene{};
      state = 0;
    }
  }

  bool get() {
    if (state == 0) {
      if (current() && current() != this) current()->release();
      current() = this;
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

struct FrameSize {
  int width, height;
};

double peakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) * 1024.0;  // Linux reports KiB
}

void frameBenchmark(benchmark::State& state, LazyScene* lazy, FrameSize size, tessera::RenderPath path,
                    tessera::Isa isa, int threads) {
  if (!lazy->get()) {
    state.SkipWithError(lazy->why.c_str());
    return;
  }
  const int width = size.width, height = size.height;
  tessera::RenderOptions o;
  o.shading = tessera::Shading::kPhong;
  o.cull = tessera::CullMode::kNone;
  o.force_repeat_trilinear = true;
  o.srgb = false;
  o.normal_maps = false;  // the compare's settings: the peer has no normal maps
  o.path = path;
  o.isa = isa;
  o.threads = threads;
  tessera::FrameMemory color(size_t(width) * height * 4);
  tessera::FramebufferView fb;
  fb.color = color.data();
  fb.width = width;
  fb.height = height;
  fb.row_stride = size_t(width) * 4;
  tessera::RenderStats stats;
  // One untimed frame first: loads textures into cache, sizes the renderer's scratch memory.
  const tessera::Status warm = tessera::render(lazy->scene, lazy->camera, o, fb, &stats);
  if (!warm.ok()) {
    state.SkipWithError(warm.error.c_str());
    return;
  }
  tessera::RenderStats::Stages sum;
  double engine_ms = 0.0;
  for (auto _ : state) {
    const tessera::Status s = tessera::render(lazy->scene, lazy->camera, o, fb, &stats);
    if (!s.ok()) {
      state.SkipWithError(s.error.c_str());
      return;
    }
    benchmark::DoNotOptimize(color.data());
    sum.prepare_ms += stats.stages.prepare_ms;
    sum.geometry_ms += stats.stages.geometry_ms;
    sum.setup_ms += stats.stages.setup_ms;
    sum.raster_ms += stats.stages.raster_ms;
    sum.resolve_ms += stats.stages.resolve_ms;
    engine_ms += stats.milliseconds;
  }
  using benchmark::Counter;
  // Every frame of a case is the same work, so the last frame's counts stand for all of them.
  state.counters["triangles"] = double(stats.triangles_in);
  state.counters["pixels_shaded"] = double(stats.pixels_shaded);
  state.counters["tiles_touched"] = double(stats.tiles_touched);
  state.counters["triangles/s"] = Counter(double(stats.triangles_in), Counter::kIsIterationInvariantRate);
  state.counters["pixels/s"] = Counter(double(width) * height, Counter::kIsIterationInvariantRate);
  state.counters["prepare_ms"] = Counter(sum.prepare_ms, Counter::kAvgIterations);
  state.counters["geometry_ms"] = Counter(sum.geometry_ms, Counter::kAvgIterations);
  state.counters["setup_ms"] = Counter(sum.setup_ms, Counter::kAvgIterations);
  state.counters["raster_ms"] = Counter(sum.raster_ms, Counter::kAvgIterations);
  state.counters["resolve_ms"] = Counter(sum.resolve_ms, Counter::kAvgIterations);
  // Issue 4's front-end measure: clipping, cull, set-up and binning per submitted triangle,
  // in core time: the stage's wall time times its threads (exact on one thread, an upper
  // bound on more, where binning runs on one of them).
  state.counters["setup_ns_per_triangle"] =
      Counter(sum.setup_ms * 1e6 * double(stats.threads) / double(std::max<uint64_t>(1, stats.triangles_in)),
              Counter::kAvgIterations);
  state.counters["engine_ms"] = Counter(engine_ms, Counter::kAvgIterations);
  state.counters["memory_bytes"] = Counter(double(stats.memory_bytes), Counter::kDefaults, Counter::kIs1024);
  state.counters["peak_rss_bytes"] = Counter(peakRssBytes(), Counter::kDefaults, Counter::kIs1024);
  state.counters["threads"] = double(stats.threads);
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

// ---------------------------------------------------------------------------------------------
// Our own flags

[[noreturn]] void usageError(const std::string& message) {
  std::fprintf(stderr, "tessera-bench: %s\n", message.c_str());
  std::exit(2);
}

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> r;
  size_t begin = 0;
  while (begin <= s.size()) {
    const size_t end = std::min(s.find(',', begin), s.size());
    r.push_back(s.substr(begin, end - begin));
    begin = end + 1;
  }
  return r;
}

int parsePositive(const std::string& s, int max, const char* flag) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || v < 1 || v > max)
    usageError(std::string(flag) + ": '" + s + "' is not an integer in 1.." + std::to_string(max));
  return int(v);
}

std::vector<FrameSize> parseSizes(const std::string& list) {
  std::vector<FrameSize> r;
  for (const std::string& item : splitCommas(list)) {
    const size_t x = item.find('x');
    if (x == std::string::npos) usageError("--frame_sizes: '" + item + "' is not WxH (e.g. 1920x1080)");
    const FrameSize size{parsePositive(item.substr(0, x), 16384, "--frame_sizes"),
                         parsePositive(item.substr(x + 1), 16384, "--frame_sizes")};
    if (std::none_of(r.begin(), r.end(), [&](FrameSize s) { return s.width == size.width && s.height == size.height; }))
      r.push_back(size);  // one benchmark per name
  }
  return r;
}

std::vector<int> parseThreads(const std::string& list) {
  std::vector<int> r;
  for (const std::string& item : splitCommas(list)) {
    const int n = parsePositive(item, 1024, "--frame_threads");
    if (std::find(r.begin(), r.end(), n) == r.end()) r.push_back(n);  // one benchmark per name
  }
  return r;
}

std::vector<int> defaultThreads() {
  const int hw = int(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<int> r;
  for (int n = 1; n < hw; n *= 2) r.push_back(n);
  r.push_back(hw);
  return r;
}

// Takes --frame_sizes / --frame_threads out of argv (Google Benchmark rejects flags it does
// not know) and reports whether a --benchmark_filter was given.
bool takeOwnFlags(int* argc, char** argv, std::vector<FrameSize>* sizes, std::vector<int>* threads) {
  bool has_filter = false;
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const char* a = argv[i];
    if (!std::strncmp(a, "--frame_sizes=", 14)) {
      *sizes = parseSizes(a + 14);
    } else if (!std::strncmp(a, "--frame_threads=", 16)) {
      *threads = parseThreads(a + 16);
    } else if (!std::strcmp(a, "--frame_sizes") || !std::strcmp(a, "--frame_threads")) {
      usageError(std::string(a) + " needs a value: " + a + "=LIST");
    } else {
      if (!std::strncmp(a, "--benchmark_filter", 18)) has_filter = true;
      argv[out++] = argv[i];
    }
  }
  *argc = out;
  argv[out] = nullptr;
  return has_filter;
}

std::string sizeName(FrameSize s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

int main(int argc, char** argv) {
  std::vector<FrameSize> sizes = {{640, 480}, {1920, 1080}, {3840, 2160}};
  std::vector<int> thread_counts = defaultThreads();
  const bool has_filter = takeOwnFlags(&argc, argv, &sizes, &thread_counts);
  // Without a filter Google Benchmark would run the whole matrix (hours on a small machine).
  std::vector<char*> args(argv, argv + argc);
  std::string default_filter = "--benchmark_filter=^(Kernel/|Frame/[^/]+/1920x1080/(reference/scalar|fast/best/threads:[0-9]+)/)";
  if (!has_filter) {
    std::fprintf(stderr, "tessera-bench: no --benchmark_filter: the default set (%s); --benchmark_filter=. for all\n",
                 default_filter.c_str() + 19);
    args.push_back(default_filter.data());
  }
  args.push_back(nullptr);
  int bench_argc = int(args.size()) - 1;

  std::string size_list, thread_list;
  for (FrameSize s : sizes) size_list += (size_list.empty() ? "" : ",") + sizeName(s);
  for (int t : thread_counts) thread_list += (thread_list.empty() ? "" : ",") + std::to_string(t);
  benchmark::AddCustomContext("cpu", cpuName());
  benchmark::AddCustomContext("available_isas", availableIsaList());
  benchmark::AddCustomContext("hardware_threads", std::to_string(std::thread::hardware_concurrency()));
  benchmark::AddCustomContext("frame_sizes", size_list);
  benchmark::AddCustomContext("frame_threads", thread_list);
  benchmark::AddCustomContext("frame_conventions", "auto camera, light at the eye, phong, forced samplers, "
                                                   "cull none, linear colour");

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
  using tessera::Isa;
  using tessera::RenderPath;
  // Registered scene by scene (one scene in memory at a time, see LazyScene).
  for (const SceneCase& c : cases) {
    scenes.push_back(std::make_unique<LazyScene>());
    LazyScene* lazy = scenes.back().get();
    lazy->make = c.make;
    for (FrameSize size : sizes) {
      const std::string base = std::string("Frame/") + c.name + "/" + sizeName(size) + "/";
      benchmark::RegisterBenchmark((base + "reference/scalar").c_str(), [lazy, size](benchmark::State& s) {
        frameBenchmark(s, lazy, size, RenderPath::kReference, Isa::kBest, 1);
      })->Unit(benchmark::kMillisecond)->UseRealTime();
      for (Isa isa : tessera::availableIsas())
        benchmark::RegisterBenchmark((base + "fast/" + tessera::isaName(isa)).c_str(),
                                     [lazy, size, isa](benchmark::State& s) {
                                       frameBenchmark(s, lazy, size, RenderPath::kFast, isa, 1);
                                     })->Unit(benchmark::kMillisecond)->UseRealTime();
      for (int n : thread_counts)
        benchmark::RegisterBenchmark((base + "fast/best/threads:" + std::to_string(n)).c_str(),
                                     [lazy, size, n](benchmark::State& s) {
                                       frameBenchmark(s, lazy, size, RenderPath::kFast, Isa::kBest, n);
                                     })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }

  benchmark::Initialize(&bench_argc, args.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
