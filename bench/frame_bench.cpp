// Whole-frame benchmarks: the reference renderer on the llvmpipe peer's scenes and the shared
// glTF assets, at 1920x1080, with the peer's conventions (auto camera, light at the eye,
// phong, forced samplers, no culling, linear colour). Scenes whose files are missing are
// not registered (a message says so).
//
//   build/bench/tessera-bench --benchmark_filter=Frame --benchmark_min_time=2
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "tessera/gltf.h"
#include "tessera/render.h"

namespace {

struct SceneCase {
  const char* name;
  std::function<bool(tessera::Scene*)> make;
};

std::string sharedAsset(const char* relative) {
  return std::string(TESSERA_SHARED_DIR) + "/assets/" + relative;
}

bool loadAsset(const char* relative, tessera::Scene* scene) {
  const std::string path = sharedAsset(relative);
  if (!std::filesystem::exists(path)) return false;
  tessera::GltfLoadOptions o;
  o.srgb = false;
  tessera::Status s = tessera::loadGltf(path, o, scene);
  if (!s.ok()) std::fprintf(stderr, "frame_bench: %s\n", s.error.c_str());
  return s.ok();
}

std::string cpuName() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

void frameBenchmark(benchmark::State& state, std::shared_ptr<tessera::Scene> scene, int width,
                    int height) {
  const tessera::Camera camera = tessera::frameScene(*scene);
  if (scene->lights.empty()) {
    tessera::Light l;
    l.position = camera.eye;
    scene->lights.push_back(l);
  }
  tessera::RenderOptions o;
  o.cull = tessera::CullMode::kNone;
  o.force_repeat_trilinear = true;
  o.srgb = false;
  std::vector<uint8_t> color(size_t(width) * height * 4);
  tessera::FramebufferView fb;
  fb.color = color.data();
  fb.width = width;
  fb.height = height;
  fb.row_stride = size_t(width) * 4;
  tessera::RenderStats stats;
  for (auto _ : state) {
    tessera::Status s = tessera::render(*scene, camera, o, fb, &stats);
    if (!s.ok()) {
      state.SkipWithError(s.error.c_str());
      break;
    }
  }
  state.counters["triangles"] = double(stats.triangles_in);
  state.counters["pixels_shaded"] = double(stats.pixels_shaded);
  state.counters["triangles/s"] =
      benchmark::Counter(double(stats.triangles_in), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pixels/s"] =
      benchmark::Counter(double(width) * height, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel("path=reference target=scalar threads=1");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu", cpuName());
  benchmark::AddCustomContext("hardware_threads", std::to_string(std::thread::hardware_concurrency()));
  const SceneCase cases[] = {
      {"sphere64", [](tessera::Scene* s) { *s = tessera::makePeerSphere(64, false); return true; }},
      {"sphere512", [](tessera::Scene* s) { *s = tessera::makePeerSphere(512, false); return true; }},
      {"grid1000", [](tessera::Scene* s) { *s = tessera::makePeerGrid(1000, false); return true; }},
      {"Duck", [](tessera::Scene* s) { return loadAsset("Duck/glTF-Binary/Duck.glb", s); }},
      {"DamagedHelmet", [](tessera::Scene* s) { return loadAsset("DamagedHelmet/glTF-Binary/DamagedHelmet.glb", s); }},
      {"Avocado", [](tessera::Scene* s) { return loadAsset("Avocado/glTF/Avocado.gltf", s); }},
      {"BoxTextured", [](tessera::Scene* s) { return loadAsset("BoxTextured/glTF-Binary/BoxTextured.glb", s); }},
      {"StanfordBunny", [](tessera::Scene* s) { return loadAsset("StanfordBunny/glTF/StanfordBunny.gltf", s); }},
      {"Buggy", [](tessera::Scene* s) { return loadAsset("Buggy/glTF-derived-from-Draco/Buggy.gltf", s); }},
  };
  // Scenes are built lazily inside the first run, so a filtered run does not load them all.
  for (const SceneCase& c : cases) {
    auto scene = std::make_shared<tessera::Scene>();
    auto made = std::make_shared<int>(0);  // 0 = not yet, 1 = ok, -1 = unavailable
    auto make = c.make;
    const std::string name = std::string("Frame/reference/") + c.name + "/1920x1080";
    benchmark::RegisterBenchmark(name.c_str(), [scene, made, make](benchmark::State& state) {
      if (*made == 0) *made = make(scene.get()) ? 1 : -1;
      if (*made < 0) {
        state.SkipWithError("scene not available (shared assets missing?)");
        return;
      }
      frameBenchmark(state, scene, 1920, 1080);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
