// Keys of a uniform grid over space (internal to the engine): local_topology.cpp's patches
// and the refiner's creases' pass look points up by the cell they fall in.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "rdmesh/geometry.h"

namespace rdmesh {

/// Grid cells a side, at most (21-bit keys).
constexpr double kGridCells = 1 << 20;

/// Keys of a grid of side `cell` from `origin`, cells clamped to [0, kGridCells); for a box,
/// the cell is coarsened so that the box is at most kGridCells cells a side.
struct GridKey {
  Vec3 origin;
  double cell;
  GridKey(const Vec3& o, double c) : origin(o), cell(c) {}
  GridKey(const Box3& box, double wanted) : origin(box.min), cell(wanted) {
    const Vec3 e = box.max - box.min;
    cell = std::max({cell, e.x / (kGridCells - 1), e.y / (kGridCells - 1), e.z / (kGridCells - 1)});
  }
  std::array<std::int64_t, 3> at(const Vec3& p) const {
    const auto c = [&](double x, double lo) {
      return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - lo) / cell)), 0,
                                      static_cast<std::int64_t>(kGridCells) - 1);
    };
    return {c(p.x, origin.x), c(p.y, origin.y), c(p.z, origin.z)};
  }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(x) << 42 | static_cast<std::uint64_t>(y) << 21 |
           static_cast<std::uint64_t>(z);
  }
  std::uint64_t operator()(const Vec3& p) const {
    const auto c = at(p);
    return pack(c[0], c[1], c[2]);
  }
};

}  // namespace rdmesh
