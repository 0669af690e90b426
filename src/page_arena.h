// Memory for the refiner's cells and vertices, in large chunks on transparent huge pages,
// and for its large temporary buffers, each a mapping of its own on huge pages (internal to
// the engine).
//
// Why: the triangulation's cells are most of a run's memory (about 40 % of the peak) and are
// touched first when CGAL's compact container carves a new block. On this kind of virtual
// machine a first touch of a 4 KiB page costs 5–10 µs (the host backs guest memory lazily),
// and the cells were half of a run's page faults (16k faults on knot1 at 0.5 %, one
// thread, about 9 % of the run). Blocks bump-allocated from 2 MiB-aligned chunks that are
// advised MADV_HUGEPAGE take one fault per 2 MiB and fewer TLB misses when the conflict
// search walks the cells: knot1 0.5 % one thread 9 % faster (16.3k → 7.9k faults).
// Where the system's transparent huge pages are off the advice is ignored and the chunks
// behave as plain anonymous memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <new>
#include <type_traits>
#include <vector>

namespace rdmesh {

class PageArena {
 public:
  /// The process's arena (shared by every triangulation; thread-safe).
  static PageArena& shared();

  /// `bytes` (rounded up to 64) from the current chunk, or from a new one of
  /// max(kChunkBytes, bytes rounded up to 2 MiB). Throws std::bad_alloc when the system
  /// refuses the mapping.
  void* allocate(std::size_t bytes);
  /// Gives back what allocate(bytes) returned. A chunk is unmapped once all of it has been
  /// given back (space given back inside a live chunk is not reused: the compact container
  /// frees its blocks only all at once, when the triangulation is cleared or destroyed).
  void deallocate(void* p, std::size_t bytes) noexcept;

  /// Bytes mapped now (chunks not yet given back in full), for tests.
  std::size_t mapped_bytes() const;

  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kChunkBytes = std::size_t{64} << 20;

  PageArena() = default;
  PageArena(const PageArena&) = delete;
  PageArena& operator=(const PageArena&) = delete;
  ~PageArena();

 private:
  struct Chunk {
    void* mapping;
    std::size_t mapping_bytes;
    char* begin;         // 2 MiB-aligned, inside the mapping
    std::size_t bytes;   // usable from begin
    std::size_t used;    // bump offset
    std::size_t live;    // allocated and not given back
  };
  mutable std::mutex mutex_;
  std::vector<Chunk> chunks_;  // the last one is the one allocated from
};

/// A standard allocator of T from PageArena::shared(), for the containers of long-lived
/// objects that are freed all at once (the triangulation's cells and vertices).
template <class T>
class PageArenaAllocator {
 public:
  using value_type = T;
  using propagate_on_container_move_assignment = std::true_type;
  using is_always_equal = std::true_type;

  PageArenaAllocator() noexcept = default;
  template <class U>
  PageArenaAllocator(const PageArenaAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    static_assert(alignof(T) <= 64, "the arena aligns to 64 bytes");
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(PageArena::shared().allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    PageArena::shared().deallocate(p, n * sizeof(T));
  }
  friend bool operator==(const PageArenaAllocator&, const PageArenaAllocator&) { return true; }
  friend bool operator!=(const PageArenaAllocator&, const PageArenaAllocator&) { return false; }
};

/// Memory of its own on transparent huge pages for one large temporary buffer: `bytes`
/// rounded up to 2 MiB, 2 MiB-aligned, zero-filled on first touch, given back with
/// release_huge(p, bytes). Throws std::bad_alloc when the system refuses the mapping.
void* map_huge(std::size_t bytes);
void release_huge(void* p, std::size_t bytes) noexcept;

/// A standard allocator for the large buffers a run makes and drops again (the extraction's
/// records, the queue's slab, the edge lists of the topology checks): an allocation
/// of kHugeFrom bytes or more is a mapping of its own on huge pages (map_huge), one page
/// fault per 2 MiB instead of one per 4 KiB; a smaller one comes from operator new.
template <class T>
class HugePageAllocator {
 public:
  using value_type = T;
  using is_always_equal = std::true_type;
  static constexpr std::size_t kHugeFrom = std::size_t{1} << 20;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    static_assert(alignof(T) <= alignof(std::max_align_t), "over-aligned types are not supported");
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugeFrom) return static_cast<T*>(::operator new(bytes));
    return static_cast<T*>(map_huge(bytes));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugeFrom)
      ::operator delete(p);
    else
      release_huge(p, bytes);
  }
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) { return true; }
  friend bool operator!=(const HugePageAllocator&, const HugePageAllocator&) { return false; }
};

/// A vector whose large buffers are on huge pages (HugePageAllocator).
template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace rdmesh
