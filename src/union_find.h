#pragma once
// Union-find over 0..n-1 whose roots are the smallest member of each set (so results do
// not depend on the order of the unions). Internal to the core library.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace rdmesh {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace rdmesh
