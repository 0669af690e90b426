// PageArena (page_arena.h).

#include "page_arena.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>

namespace rdmesh {

namespace {

constexpr std::size_t kAlign = 64;

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

// What allocate(bytes) takes from a chunk.
std::size_t block_bytes(std::size_t bytes) { return round_up(bytes == 0 ? 1 : bytes, kAlign); }

}  // namespace

PageArena& PageArena::shared() {
  // Never destroyed: cells may be given back by static objects' destructors at exit.
  static PageArena* arena = new PageArena;
  return *arena;
}

PageArena::~PageArena() {
  for (const Chunk& c : chunks_) munmap(c.mapping, c.mapping_bytes);
}

void* PageArena::allocate(std::size_t bytes) {
  if (bytes > (std::size_t{1} << 46)) throw std::bad_alloc();
  bytes = block_bytes(bytes);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (chunks_.empty() || chunks_.back().used + bytes > chunks_.back().bytes) {
    const std::size_t usable = std::max(kChunkBytes, round_up(bytes, kHugePage));
    // One huge page more than needed, to start at a 2 MiB boundary; MAP_NORESERVE: only
    // the pages touched count against the system's commit limit.
    const std::size_t mapping_bytes = usable + kHugePage;
    void* mapping = mmap(nullptr, mapping_bytes, PROT_READ | PROT_WRITE,
                         MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (mapping == MAP_FAILED) throw std::bad_alloc();
    const auto address = reinterpret_cast<std::uintptr_t>(mapping);
    char* begin = reinterpret_cast<char*>(round_up(address, kHugePage));
#ifdef MADV_HUGEPAGE
    madvise(begin, usable, MADV_HUGEPAGE);  // advice only: its failure changes nothing
#endif
    chunks_.push_back(Chunk{mapping, mapping_bytes, begin, usable, 0, 0});
  }
  Chunk& c = chunks_.back();
  void* p = c.begin + c.used;
  c.used += bytes;
  c.live += bytes;
  return p;
}

void PageArena::deallocate(void* p, std::size_t bytes) noexcept {
  if (p == nullptr) return;
  bytes = block_bytes(bytes);
  const std::lock_guard<std::mutex> lock(mutex_);
  const char* at = static_cast<const char*>(p);
  for (std::size_t i = chunks_.size(); i-- > 0;) {
    Chunk& c = chunks_[i];
    if (at < c.begin || at >= c.begin + c.bytes) continue;
    c.live -= bytes;
    if (c.live == 0) {
      munmap(c.mapping, c.mapping_bytes);
      chunks_.erase(chunks_.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return;
  }
}

void* map_huge(std::size_t bytes) {
  if (bytes > (std::size_t{1} << 46)) throw std::bad_alloc();
  const std::size_t usable = round_up(bytes == 0 ? 1 : bytes, PageArena::kHugePage);
  // One huge page more than needed, then the unaligned head and tail given back: what is
  // left is exactly [begin, begin + usable), so release_huge needs nothing but the size.
  const std::size_t mapping_bytes = usable + PageArena::kHugePage;
  void* mapping = mmap(nullptr, mapping_bytes, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (mapping == MAP_FAILED) throw std::bad_alloc();
  char* const first = static_cast<char*>(mapping);
  char* const begin = reinterpret_cast<char*>(
      round_up(reinterpret_cast<std::uintptr_t>(mapping), PageArena::kHugePage));
  if (begin > first) munmap(first, static_cast<std::size_t>(begin - first));
  char* const end = begin + usable;
  if (first + mapping_bytes > end) munmap(end, static_cast<std::size_t>(first + mapping_bytes - end));
#ifdef MADV_HUGEPAGE
  madvise(begin, usable, MADV_HUGEPAGE);  // advice only: its failure changes nothing
#endif
  return begin;
}

void release_huge(void* p, std::size_t bytes) noexcept {
  if (p != nullptr) munmap(p, round_up(bytes == 0 ? 1 : bytes, PageArena::kHugePage));
}

std::size_t PageArena::mapped_bytes() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::size_t total = 0;
  for (const Chunk& c : chunks_) total += c.mapping_bytes;
  return total;
}

}  // namespace rdmesh
