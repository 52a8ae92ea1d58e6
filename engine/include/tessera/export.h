/* tessera/export.h — the library version and the symbol-visibility macro of every public
 * declaration. Included by each public header; valid C and C++.
 *
 * libtessera.so is compiled with hidden visibility: only declarations marked TESSERA_API
 * (the C ABI of tessera.h and the C++ API of scene.h, render.h, gltf.h, renderer.h) are
 * exported. The same headers serve the static library libtessera.a unchanged. */
#ifndef TESSERA_EXPORT_H_
#define TESSERA_EXPORT_H_

/* The version of these headers (semantic versioning; 0.x: any minor release may change the
 * ABI). tessera_version() (tessera.h) and tessera::version() (renderer.h) return the version
 * of the library actually loaded, encoded as TESSERA_VERSION_ENCODE(major, minor, patch). */
#define TESSERA_VERSION_MAJOR 0
#define TESSERA_VERSION_MINOR 1
#define TESSERA_VERSION_PATCH 0
#define TESSERA_VERSION_ENCODE(major, minor, patch) \
  (((unsigned)(major) << 22) | ((unsigned)(minor) << 12) | (unsigned)(patch))
#define TESSERA_VERSION \
  TESSERA_VERSION_ENCODE(TESSERA_VERSION_MAJOR, TESSERA_VERSION_MINOR, TESSERA_VERSION_PATCH)

#if defined(__GNUC__) || defined(__clang__)
#define TESSERA_API __attribute__((visibility("default")))
#else
#define TESSERA_API
#endif

#endif /* TESSERA_EXPORT_H_ */
