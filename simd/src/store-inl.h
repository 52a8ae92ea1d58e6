// Store family: store_row, storeRowTwin() of store.h with vectors, and streaming stores for
// the destination's whole 64-byte lines when asked (the rest with plain stores: a streamed
// partial line would go to memory as a partial write).
#if defined(TESSERA_SIMD_STORE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TESSERA_SIMD_STORE_INL_H_
#undef TESSERA_SIMD_STORE_INL_H_
#else
#define TESSERA_SIMD_STORE_INL_H_
#endif

#include <cstddef>
#include <cstdint>

#include <hwy/highway.h>

#include "tessera/simd/store.h"

HWY_BEFORE_NAMESPACE();
namespace tessera::simd::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Words [i, end) of a row as vectors of bytes (whole vectors only; returns where it stopped),
// bytes 0 and 2 of each word swapped by a shuffle within 16-byte blocks when `swap`.
template <bool kStream, class D>
HWY_INLINE size_t StoreWords(D d, uint8_t* dst, const uint8_t* src, size_t i, size_t end, bool swap) {
  const size_t n = hn::Lanes(d) / 4;  // words per vector
  alignas(16) static constexpr uint8_t kSwap[16] = {2, 1, 0, 3, 6, 5, 4, 7, 10, 9, 8, 11, 14, 13, 12, 15};
  const auto pattern = hn::LoadDup128(d, kSwap);
  for (; i + n <= end; i += n) {
    auto v = hn::LoadU(d, src + 4 * i);
    if (swap) v = hn::TableLookupBytes(v, pattern);
    if (kStream) hn::Stream(v, d, dst + 4 * i);
    else hn::StoreU(v, d, dst + 4 * i);
  }
  return i;
}

HWY_NOINLINE void StoreRow(uint8_t* dst, const uint8_t* src, size_t count, bool swap_rb, bool stream) {
  const hn::ScalableTag<uint8_t> d;
  if (hn::Lanes(d) < 16) {  // SCALAR: no byte shuffles
    storeRowTwin(dst, src, count, swap_rb);
    return;
  }
  size_t i = 0;
  // Streaming: the words up to dst's first line boundary plainly, then whole lines (a line
  // is a whole number of vectors, and Stream wants aligned ones). Only a word-aligned dst
  // reaches a line boundary in whole words.
  if (stream && reinterpret_cast<uintptr_t>(dst) % 4 == 0) {
    const size_t to_line = (kStreamLineBytes - reinterpret_cast<uintptr_t>(dst) % kStreamLineBytes) %
                           kStreamLineBytes / 4;
    if (to_line < count) {
      constexpr size_t kLineWords = kStreamLineBytes / 4;
      const size_t lines_end = to_line + (count - to_line) / kLineWords * kLineWords;
      const hn::CappedTag<uint8_t, 16> d16;  // the head: at most 15 words
      const size_t head = StoreWords<false>(d16, dst, src, 0, to_line, swap_rb);
      storeRowTwin(dst + 4 * head, src + 4 * head, to_line - head, swap_rb);
      i = StoreWords<true>(d, dst, src, to_line, lines_end, swap_rb);
    }
  }
  i = StoreWords<false>(d, dst, src, i, count, swap_rb);
  storeRowTwin(dst + 4 * i, src + 4 * i, count - i, swap_rb);
}

}  // namespace tessera::simd::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // include guard
