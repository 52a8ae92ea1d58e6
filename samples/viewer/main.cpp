// tessera-viewer: an interactive window on a glTF file (or the built-in demo scene). tessera
// renders each frame straight into the memory of an SDL streaming texture -- no intermediate
// image, no copy -- and SDL puts that texture on screen.
//
//   mouse  left-drag orbits around the target, the wheel zooms
//   keys   1/2/3 flat/gouraud/phong, F cycles the texture filter, N toggles normal maps,
//          I the instruction set, T the thread count (1, 2, all), R resets the camera,
//          Esc or Q quits
//   title  frame time, triangle counts and the current settings
//
// The first frame is exactly what `tessera-render SCENE` draws (same auto camera, same light
// at the eye, same defaults), which tools/ci-viewer.sh checks byte for byte through
// --frames N --screenshot OUT.png: render N frames, save the window's pixels, exit.
// Exit status: 0 success, 1 runtime error (message on stderr), 2 usage error.
#define SDL_MAIN_HANDLED  // plain main(): no SDL2main library needed
#include <SDL.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tessera/gltf.h"
#include "tessera/render.h"

namespace {

const char* kUsage =
    "usage: tessera-viewer [SCENE.gltf|SCENE.glb] [--width W] [--height H] [--frames N] [--screenshot OUT.png]\n"
    "With no scene, shows the built-in demo scene. Window size 960x540 by default.\n"
    "  --frames N            render N frames, then exit (with --screenshot: save the last one)\n"
    "  --screenshot FILE     write the window's pixels after the last frame as an RGBA8 PNG\n"
    "Mouse: left-drag orbits, wheel zooms. Keys: 1/2/3 flat/gouraud/phong, F filter,\n"
    "N normal maps on/off, I instruction set, T threads (1, 2, all), R reset camera, Esc/Q quit.\n";

// Orbit of the camera around its target, relative to the home (initial) camera.
struct Orbit {
  float yaw = 0.0f;    // radians around the world y axis
  float pitch = 0.0f;  // radians of elevation added
  float zoom = 1.0f;   // distance factor
};

// Elevation of the eye above the target's horizontal plane, in radians.
float elevationOf(const tessera::Camera& c) {
  const glm::vec3 v = c.eye - c.target;
  return std::asin(std::clamp(v.y / glm::length(v), -1.0f, 1.0f));
}

// Stay short of the poles, where the view direction would become parallel to up (y).
constexpr float kMaxElevation = 1.55f;

tessera::Camera orbitCamera(const tessera::Camera& home, const Orbit& o) {
  // Untouched: the home camera itself, bit for bit (the CLI's camera, see the header).
  if (o.yaw == 0.0f && o.pitch == 0.0f && o.zoom == 1.0f) return home;
  const glm::vec3 v = home.eye - home.target;
  const float r = glm::length(v) * o.zoom;
  const float azimuth = std::atan2(v.x, v.z) + o.yaw;
  const float elevation = std::clamp(elevationOf(home) + o.pitch, -kMaxElevation, kMaxElevation);
  tessera::Camera c = home;
  c.eye = home.target + r * glm::vec3(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                                      std::cos(elevation) * std::cos(azimuth));
  c.znear = home.znear * o.zoom;  // keep near/far proportional to the distance
  c.zfar = home.zfar * o.zoom;
  return c;
}

int fail(const char* what) {
  std::fprintf(stderr, "tessera-viewer: %s: %s\n", what, SDL_GetError());
  return 1;
}

int usage(const std::string& message) {
  std::fprintf(stderr, "tessera-viewer: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tessera;
  std::string scene_path, screenshot;
  int width = 960, height = 540, frames = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto number = [&](int lo, int hi, int* out) {
      char* end = nullptr;
      const long v = i + 1 < argc ? std::strtol(argv[i + 1], &end, 10) : 0;
      if (i + 1 >= argc || end == argv[i + 1] || *end || v < lo || v > hi) return false;
      *out = int(v);
      ++i;
      return true;
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--width" || a == "--height") {
      if (!number(1, 16384, a == "--width" ? &width : &height)) return usage(a + ": expected an integer in 1..16384");
    } else if (a == "--frames") {
      if (!number(1, 1000000, &frames)) return usage("--frames: expected an integer in 1..1000000");
    } else if (a == "--screenshot") {
      if (i + 1 >= argc) return usage("--screenshot needs a file name");
      screenshot = argv[++i];
    } else if (a[0] == '-') {
      return usage("unknown option " + a);
    } else if (!scene_path.empty()) {
      return usage("more than one scene file given");
    } else {
      scene_path = a;
    }
  }
  if (!screenshot.empty() && frames == 0) frames = 1;

  // The scene and the home camera, as tessera-render chooses them by default.
  Scene scene;
  Camera home;
  std::string title_name = "demo";
  if (scene_path.empty()) {
    scene = makeDemoScene(&home);
  } else {
    std::vector<std::string> warnings;
    Status s = loadGltf(scene_path, GltfLoadOptions{}, &scene, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "tessera-viewer: warning: %s\n", w.c_str());
    if (!s.ok()) {
      std::fprintf(stderr, "tessera-viewer: %s\n", s.error.c_str());
      return 1;
    }
    glm::vec3 lo, hi;
    if (!sceneBounds(scene, &lo, &hi)) {
      std::fprintf(stderr, "tessera-viewer: %s: the scene draws nothing\n", scene_path.c_str());
      return 1;
    }
    home = frameScene(scene);
    title_name = scene_path.substr(scene_path.find_last_of('/') + 1);
  }
  // A scene without lights gets one at the eye, which follows the camera (a headlight).
  const bool headlight = scene.lights.empty();
  if (headlight) scene.lights.push_back(Light{});

  SDL_SetMainReady();
  if (SDL_Init(SDL_INIT_VIDEO) != 0) return fail("SDL_Init");
  SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "nearest");  // 1:1 pixels, never filtered
  SDL_Window* window = SDL_CreateWindow("tessera-viewer", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width,
                                        height, SDL_WINDOW_RESIZABLE);
  if (!window) return fail("SDL_CreateWindow");
  SDL_Renderer* renderer = SDL_CreateRenderer(window, -1, 0);
  if (!renderer) return fail("SDL_CreateRenderer");

  // The engine writes RGBA8 or BGRA8 bytes; SDL's *32 format aliases name bytes in memory.
  // Take the one the renderer lists first, so the upload needs no conversion.
  Uint32 sdl_format = SDL_PIXELFORMAT_BGRA32;
  PixelFormat format = PixelFormat::kBGRA8;
  SDL_RendererInfo info;
  if (SDL_GetRendererInfo(renderer, &info) == 0) {
    for (Uint32 i = 0; i < info.num_texture_formats; ++i) {
      if (info.texture_formats[i] == SDL_PIXELFORMAT_RGBA32 || info.texture_formats[i] == SDL_PIXELFORMAT_BGRA32) {
        sdl_format = info.texture_formats[i];
        format = sdl_format == SDL_PIXELFORMAT_RGBA32 ? PixelFormat::kRGBA8 : PixelFormat::kBGRA8;
        break;
      }
    }
  }

  SDL_Texture* texture = nullptr;
  int tex_w = 0, tex_h = 0;
  RenderOptions options;  // tessera-render's defaults
  const std::vector<Isa> isas = availableIsas();
  int isa_index = -1;  // -1: best
  Orbit orbit;
  bool dragging = false, dirty = true, running = true;
  int frame = 0, status = 0;

  while (running) {
    // Interactive: sleep until an event arrives; headless: never wait.
    SDL_Event e;
    bool have = frames || dirty ? SDL_PollEvent(&e) : SDL_WaitEvent(&e);
    for (; have; have = SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) running = false;
      else if (e.type == SDL_WINDOWEVENT) dirty = true;  // resized, exposed
      else if (e.type == SDL_MOUSEBUTTONDOWN && e.button.button == SDL_BUTTON_LEFT) dragging = true;
      else if (e.type == SDL_MOUSEBUTTONUP && e.button.button == SDL_BUTTON_LEFT) dragging = false;
      else if (e.type == SDL_MOUSEMOTION && dragging) {
        orbit.yaw -= 0.01f * e.motion.xrel;
        const float el = elevationOf(home);  // pitch stops at the poles, so no dead zone builds up
        orbit.pitch = std::clamp(orbit.pitch + 0.01f * e.motion.yrel, -kMaxElevation - el, kMaxElevation - el);
        dirty = true;
      } else if (e.type == SDL_MOUSEWHEEL) {
        const int steps = e.wheel.direction == SDL_MOUSEWHEEL_FLIPPED ? -e.wheel.y : e.wheel.y;
        orbit.zoom = std::clamp(orbit.zoom * std::pow(0.9f, float(steps)), 0.02f, 50.0f);
        dirty = true;
      } else if (e.type == SDL_KEYDOWN) {
        dirty = true;
        switch (e.key.keysym.sym) {
          case SDLK_ESCAPE: case SDLK_q: running = false; break;
          case SDLK_1: options.shading = Shading::kFlat; break;
          case SDLK_2: options.shading = Shading::kGouraud; break;
          case SDLK_3: options.shading = Shading::kPhong; break;
          case SDLK_f: options.filter = FilterOverride((int(options.filter) + 1) % 4); break;  // file, nearest, bilinear, trilinear
          case SDLK_n: options.normal_maps = !options.normal_maps; break;
          case SDLK_i:
            isa_index = (isa_index + 1) % int(isas.size());
            options.isa = isas[size_t(isa_index)];
            break;
          case SDLK_t: options.threads = options.threads == 0 ? 1 : options.threads == 1 ? 2 : 0; break;
          case SDLK_r: orbit = Orbit{}; break;
          default: dirty = false;
        }
      }
    }
    if (!running || !(dirty || frames)) continue;
    dirty = false;

    // A texture the size of the window's pixels (re)made when that size changes.
    int w = 0, h = 0;
    if (SDL_GetRendererOutputSize(renderer, &w, &h) != 0) { status = fail("SDL_GetRendererOutputSize"); break; }
    if (!texture || w != tex_w || h != tex_h) {
      if (texture) SDL_DestroyTexture(texture);
      texture = SDL_CreateTexture(renderer, sdl_format, SDL_TEXTUREACCESS_STREAMING, w, h);
      if (!texture) { status = fail("SDL_CreateTexture"); break; }
      SDL_SetTextureBlendMode(texture, SDL_BLENDMODE_NONE);  // alpha is not transparency here
      tex_w = w;
      tex_h = h;
    }

    // Render straight into the texture's memory with its pitch as the row stride.
    const Camera camera = orbitCamera(home, orbit);
    if (headlight) scene.lights[0].position = camera.eye;
    void* pixels = nullptr;
    int pitch = 0;
    if (SDL_LockTexture(texture, nullptr, &pixels, &pitch) != 0) { status = fail("SDL_LockTexture"); break; }
    FramebufferView fb;
    fb.color = static_cast<uint8_t*>(pixels);
    fb.width = w;
    fb.height = h;
    fb.row_stride = size_t(pitch);
    fb.format = format;
    RenderStats stats;
    const Status s = render(scene, camera, options, fb, &stats);
    SDL_UnlockTexture(texture);
    if (!s.ok()) {
      std::fprintf(stderr, "tessera-viewer: %s\n", s.error.c_str());
      status = 1;
      break;
    }
    SDL_RenderCopy(renderer, texture, nullptr, nullptr);

    const char* shading[] = {"flat", "gouraud", "phong"};
    const char* filter[] = {"file", "nearest", "bilinear", "trilinear"};
    char title[256];
    std::snprintf(title, sizeof title,
                  "tessera-viewer - %s - %.2f ms - %llu triangles, %llu drawn - %s, filter %s, normal maps %s, %s, %d thread%s",
                  title_name.c_str(), stats.milliseconds, (unsigned long long)stats.triangles_in,
                  (unsigned long long)stats.triangles_drawn, shading[int(options.shading)], filter[int(options.filter)],
                  options.normal_maps ? "on" : "off", isaName(stats.isa), stats.threads, stats.threads == 1 ? "" : "s");
    SDL_SetWindowTitle(window, title);

    // The screenshot reads the window back (before present, while the back buffer is valid).
    if (frames && ++frame == frames) {
      running = false;
      if (!screenshot.empty()) {
        if (w != width || h != height) {
          std::fprintf(stderr, "tessera-viewer: the window is %dx%d, not the %dx%d asked for\n", w, h, width, height);
          status = 1;
          break;
        }
        std::vector<uint8_t> rgba(size_t(w) * h * 4);
        if (SDL_RenderReadPixels(renderer, nullptr, SDL_PIXELFORMAT_RGBA32, rgba.data(), w * 4) != 0) {
          status = fail("SDL_RenderReadPixels");
          break;
        }
        FramebufferView shot;
        shot.color = rgba.data();
        shot.width = w;
        shot.height = h;
        shot.row_stride = size_t(w) * 4;
        const Status ws = writePng(screenshot.c_str(), shot);
        if (!ws.ok()) {
          std::fprintf(stderr, "tessera-viewer: %s\n", ws.error.c_str());
          status = 1;
          break;
        }
      }
    }
    SDL_RenderPresent(renderer);
  }

  if (texture) SDL_DestroyTexture(texture);
  SDL_DestroyRenderer(renderer);
  SDL_DestroyWindow(window);
  SDL_Quit();
  return status;
}
