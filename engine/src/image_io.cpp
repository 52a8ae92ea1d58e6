// PNG output: the chunks, the row filter and the CRCs here, the deflate stream from Debian's
// libstb (stbi_zlib_compress). stbi_write_png would pick a filter per row by trying all five
// and read its settings from process-wide globals: measured on 1080p frames (Duck, the demo
// scene, DamagedHelmet), Paeth on every row and quality 5 encode in 60 % of its time
// (102-125 vs 166-200 ms), with files 0.4-3.5 % larger.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "tessera/render.h"

// libstb's deflate (zlib format), declared only in stb_image_write.h's implementation part.
extern "C" unsigned char* stbi_zlib_compress(unsigned char* data, int data_len, int* out_len, int quality);

namespace tessera {
namespace {

constexpr int kDeflateQuality = 5;  // stb's fastest (lower values are raised to 5)

uint32_t crc32(const uint8_t* p, size_t n, uint32_t crc = 0) {
  static const auto table = [] {
    std::vector<uint32_t> t(256);
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void putBig32(std::vector<uint8_t>* out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(uint8_t(v >> s));
}

void putChunk(std::vector<uint8_t>* out, const char type[4], const uint8_t* data, size_t n) {
  putBig32(out, uint32_t(n));
  const size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data, data + n);
  putBig32(out, crc32(out->data() + start, n + 4));
}

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

}  // namespace

Status writePng(const char* path, const FramebufferView& fb) {
  if (!path || !fb.color || fb.width < 1 || fb.height < 1)
    return Status::failure("writePng: invalid framebuffer or path");
  const std::string name = std::string("'") + path + "'";
  const auto out_of_memory = [&] { return Status::failure("writePng " + name + ": out of memory"); };
  const size_t row_bytes = size_t(fb.width) * 4;
  std::vector<uint8_t> filtered, png;
  std::vector<uint8_t> rows[2];  // this row and the one above, as RGBA
  try {
    filtered.resize((row_bytes + 1) * size_t(fb.height));
    rows[0].assign(row_bytes, 0);
    rows[1].assign(row_bytes, 0);
  } catch (const std::bad_alloc&) {
    return out_of_memory();
  }
  const bool bgra = fb.format == PixelFormat::kBGRA8;
  for (int y = 0; y < fb.height; ++y) {
    const uint8_t* src = fb.color + size_t(y) * fb.row_stride;
    uint8_t* row = rows[y & 1].data();
    const uint8_t* up = rows[(y & 1) ^ 1].data();  // zeros above the first row
    for (int x = 0; x < fb.width; ++x) {
      row[4 * x + 0] = src[4 * x + (bgra ? 2 : 0)];
      row[4 * x + 1] = src[4 * x + 1];
      row[4 * x + 2] = src[4 * x + (bgra ? 0 : 2)];
      row[4 * x + 3] = src[4 * x + 3];
    }
    uint8_t* dst = &filtered[size_t(y) * (row_bytes + 1)];
    dst[0] = 4;  // Paeth
    for (size_t i = 0; i < row_bytes; ++i) {
      const int a = i >= 4 ? row[i - 4] : 0, c = i >= 4 ? up[i - 4] : 0;
      dst[1 + i] = uint8_t(row[i] - paeth(a, up[i], c));
    }
  }
  int zlen = 0;
  const std::unique_ptr<unsigned char, void (*)(void*)> z(
      stbi_zlib_compress(filtered.data(), int(filtered.size()), &zlen, kDeflateQuality), std::free);
  if (!z) return out_of_memory();
  try {
    png.reserve(size_t(zlen) + 64);
    static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    png.insert(png.end(), kSignature, kSignature + 8);
    std::vector<uint8_t> header;
    putBig32(&header, uint32_t(fb.width));
    putBig32(&header, uint32_t(fb.height));
    header.insert(header.end(), {8, 6, 0, 0, 0});  // 8 bits, RGBA, deflate, adaptive filters, no interlace
    putChunk(&png, "IHDR", header.data(), header.size());
    putChunk(&png, "IDAT", z.get(), size_t(zlen));
    putChunk(&png, "IEND", nullptr, 0);
  } catch (const std::bad_alloc&) {
    return out_of_memory();
  }
  FILE* f = std::fopen(path, "wb");
  if (!f) return Status::failure("cannot write PNG " + name);
  const bool written = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  if (std::fclose(f) != 0 || !written) return Status::failure("cannot write PNG " + name + " (write failed)");
  return Status::success();
}

}  // namespace tessera
