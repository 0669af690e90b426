#pragma once
// The queue of bad facets: highest priority first, ties broken by the facets' vertex ids,
// so the order never depends on addresses.
//
// Owns: its entries (each naming a facet by its owning cell, that cell's generation and
// the facet's state when queued). May not touch: the triangulation; an entry whose cell
// died, or whose facet was examined again, is dropped by the driver when popped.

#include <algorithm>
#include <array>
#include <cstdint>
#include <new>
#include <vector>

#include "page_arena.h"
#include "refine/triangulation.h"

namespace rdmesh::refine {

// 48 bytes (the field order avoids padding).
struct QueueEntry {
  double priority;
  Cell_handle cell;
  std::uint64_t generation;
  double sq_radius;
  std::array<std::uint32_t, 3> ids;
  std::uint8_t index;     // the facet's index in `cell`, 0..3
  bool topology = false;  // queued by the topology repair, not by a criterion
};
static_assert(sizeof(QueueEntry) <= 48);

// Allocator of 64-byte aligned storage (for FacetQueue's keys).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const CacheLineAllocator<U>&) const { return false; }
};

// The facets to refine, highest priority first; ties broken by vertex ids (smallest first),
// so the order never depends on addresses. A 4-ary heap of 16-byte keys (priority, slot)
// over a slab of entries: a level of the sift-down compares four siblings, whose keys share
// one cache line (the heap starts three keys into 64-byte aligned storage), and only equal
// priorities look at an entry's ids. The entries never move.
class FacetQueue {
 public:
  FacetQueue() : heap_(kOffset) {}
  bool empty() const { return heap_.size() == kOffset; }
  std::size_t size() const { return heap_.size() - kOffset; }

  void push(const QueueEntry& e) {
    std::uint32_t slot;
    if (!free_.empty()) {
      slot = free_.back();
      free_.pop_back();
      slots_[slot] = e;
    } else {
      slot = static_cast<std::uint32_t>(slots_.size());
      slots_.push_back(e);
    }
    const Key key{e.priority, slot};
    heap_.push_back(key);
    Key* h = heap_.data() + kOffset;
    std::size_t j = size() - 1;
    while (j > 0) {
      const std::size_t parent = (j - 1) / 4;
      if (!before(key, h[parent])) break;
      h[j] = h[parent];
      j = parent;
    }
    h[j] = key;
  }

  // Removes and returns the first entry. \pre !empty()
  QueueEntry pop() {
    Key* h = heap_.data() + kOffset;
    const QueueEntry top = slots_[h[0].slot];
    free_.push_back(h[0].slot);
    const Key last = heap_.back();
    heap_.pop_back();
    const std::size_t n = size();
    if (n == 0) return top;
    std::size_t j = 0;
    for (;;) {
      const std::size_t first = 4 * j + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, n);
      for (std::size_t k = first + 1; k < end; ++k)
        if (before(h[k], h[best])) best = k;
      if (!before(h[best], last)) break;
      h[j] = h[best];
      j = best;
    }
    h[j] = last;
    return top;
  }

 private:
  struct Key {
    double priority;
    std::uint32_t slot;
  };
  static_assert(sizeof(Key) == 16);
  static constexpr std::size_t kOffset = 3;  // children of key i at 4i+1..4i+4: aligned
  // True when a pops before b.
  bool before(const Key& a, const Key& b) const {
    if (a.priority != b.priority) return a.priority > b.priority;
    return slots_[a.slot].ids < slots_[b.slot].ids;
  }
  std::vector<Key, CacheLineAllocator<Key>> heap_;
  HugeVector<QueueEntry> slots_;
  std::vector<std::uint32_t> free_;
};

}  // namespace rdmesh::refine
