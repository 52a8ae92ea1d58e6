// Writing finished tile rows to the caller's framebuffer: Kernels::store_row and its scalar
// twin. A 1920x1080 frame is 8 MiB of colour, more than a core's cache: written with plain
// stores, every line is first read for ownership (from memory or a shared cache, on another
// tenant's schedule on virtual machines), which cost about 1 ms of a 6 ms Duck frame here.
// Streaming (non-temporal) stores of whole lines skip that read and leave the cache to the
// tile memory; they pay off only for frames that do not fit in cache, so the caller asks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace tessera::simd {

// The destination lines written with streaming stores.
inline constexpr size_t kStreamLineBytes = 64;

// dst[0 .. 4 count) = the 4-byte words of src, bytes 0 and 2 of each swapped when swap_rb
// (RGBA8 <-> BGRA8). Any alignment; dst and src do not overlap. Kernels::store_row writes
// the same bytes and no others.
inline void storeRowTwin(uint8_t* dst, const uint8_t* src, size_t count, bool swap_rb) {
  for (size_t i = 0; i < count; ++i) {
    uint8_t w[4];
    std::memcpy(w, src + 4 * i, 4);
    if (swap_rb) {
      const uint8_t r = w[0];
      w[0] = w[2];
      w[2] = r;
    }
    std::memcpy(dst + 4 * i, w, 4);
  }
}

// Orders this thread's earlier streaming stores before its later stores (SFENCE on x86):
// call it before anything tells another thread that the rows are written.
void streamFence();

}  // namespace tessera::simd
