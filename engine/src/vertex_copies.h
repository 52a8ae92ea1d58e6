// Splitting vertices (generated normals, generated uv): the attributes of the copies (internal
// header).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tessera {

// Appends attr[s] for each s of src to a per-vertex attribute of vertex_count entries; an
// attribute of another size (absent, or not per vertex) is left alone.
template <typename T>
void appendCopies(std::vector<T>& attr, size_t vertex_count, const std::vector<uint32_t>& src) {
  if (attr.size() != vertex_count) return;
  attr.reserve(vertex_count + src.size());
  for (uint32_t s : src) attr.push_back(attr[s]);
}

}  // namespace tessera
