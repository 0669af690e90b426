// The page arena that holds the refiner's cells and vertices (src/page_arena.h).

#include <gtest/gtest.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <thread>
#include <utility>
#include <vector>

#include "page_arena.h"

namespace rdmesh {
namespace {

struct Block {
  char* p;
  std::size_t bytes;
};

bool disjoint(std::vector<Block> blocks) {
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.p < b.p; });
  for (std::size_t i = 1; i < blocks.size(); ++i)
    if (blocks[i - 1].p + blocks[i - 1].bytes > blocks[i].p) return false;
  return true;
}

TEST(PageArena, BlocksAreAlignedDisjointAndGivenBackToTheSystem) {
  PageArena arena;
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < 200; ++i) {
    const std::size_t bytes = 1000 + 37 * i;
    char* p = static_cast<char*>(arena.allocate(bytes));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u);
    std::memset(p, static_cast<int>(i & 0xff), bytes);
    blocks.push_back({p, bytes});
  }
  EXPECT_TRUE(disjoint(blocks));
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (std::size_t k = 0; k < blocks[i].bytes; k += 97)
      ASSERT_EQ(static_cast<unsigned char>(blocks[i].p[k]), i & 0xff) << "block " << i;
  EXPECT_GE(arena.mapped_bytes(), PageArena::kChunkBytes);
  for (const Block& b : blocks) arena.deallocate(b.p, b.bytes);
  EXPECT_EQ(arena.mapped_bytes(), 0u);
}

TEST(PageArena, AnAllocationLargerThanAChunkHasItsOwn) {
  PageArena arena;
  void* small = arena.allocate(64);
  const std::size_t large = PageArena::kChunkBytes + 3 * PageArena::kHugePage + 5;
  char* big = static_cast<char*>(arena.allocate(large));
  big[0] = 1;
  big[large - 1] = 2;
  EXPECT_GE(arena.mapped_bytes(), 2 * PageArena::kChunkBytes);
  EXPECT_TRUE(disjoint({{static_cast<char*>(small), 64}, {big, large}}));
  arena.deallocate(big, large);
  EXPECT_GT(arena.mapped_bytes(), 0u);  // the first chunk still holds `small`
  arena.deallocate(small, 64);
  EXPECT_EQ(arena.mapped_bytes(), 0u);
}

TEST(PageArena, TwoThreadsGetDisjointBlocks) {
  PageArena arena;
  std::vector<Block> a, b;
  const auto work = [&arena](std::vector<Block>& out, int fill) {
    for (int i = 0; i < 2000; ++i) {
      const std::size_t bytes = 3000 + static_cast<std::size_t>(i % 7) * 512;
      char* p = static_cast<char*>(arena.allocate(bytes));
      std::memset(p, fill, bytes);
      out.push_back({p, bytes});
    }
  };
  std::thread t1(work, std::ref(a), 0x11), t2(work, std::ref(b), 0x22);
  t1.join();
  t2.join();
  for (const auto& [blocks, fill] : {std::pair{&a, 0x11}, std::pair{&b, 0x22}})
    for (const Block& x : *blocks)
      ASSERT_TRUE(x.p[0] == fill && x.p[x.bytes - 1] == fill);
  std::vector<Block> all = a;
  all.insert(all.end(), b.begin(), b.end());
  EXPECT_TRUE(disjoint(all));
  for (const Block& x : all) arena.deallocate(x.p, x.bytes);
  EXPECT_EQ(arena.mapped_bytes(), 0u);
}

TEST(PageArena, TheAllocatorTypeServesAStandardContainer) {
  const std::size_t before = PageArena::shared().mapped_bytes();
  {
    std::vector<double, PageArenaAllocator<double>> v;
    for (int i = 0; i < 1000; ++i) v.push_back(i);
    EXPECT_EQ(v[999], 999.0);
    EXPECT_GT(PageArena::shared().mapped_bytes(), before);
  }
  EXPECT_EQ(PageArena::shared().mapped_bytes(), before);
}

// Whether any page of [p, p + bytes) is mapped in this process (mincore fails with ENOMEM
// on an unmapped page).
bool any_page_mapped(void* p, std::size_t bytes) {
  unsigned char resident = 0;
  for (std::size_t off = 0; off < bytes; off += 4096)
    if (mincore(static_cast<char*>(p) + off, 4096, &resident) == 0) return true;
  return false;
}

TEST(HugePages, AMappingIsAlignedZeroedAndGivenBackWhole) {
  const std::size_t bytes = 3 * (std::size_t{1} << 20) + 17;  // rounded up to 4 MiB
  char* p = static_cast<char*>(map_huge(bytes));
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % PageArena::kHugePage, 0u);
  EXPECT_TRUE(std::all_of(p, p + bytes, [](char c) { return c == 0; }));
  std::memset(p, 0x5a, 2 * PageArena::kHugePage);  // the whole rounded size is usable
  EXPECT_EQ(p[2 * PageArena::kHugePage - 1], 0x5a);
  release_huge(p, bytes);
  EXPECT_FALSE(any_page_mapped(p, 2 * PageArena::kHugePage));
}

TEST(HugePages, TheAllocatorServesSmallAndLargeVectors) {
  HugeVector<std::uint64_t> small(100, 7);
  EXPECT_EQ(small[99], 7u);
  HugeVector<std::uint64_t> large;
  constexpr std::size_t n = 3 * HugePageAllocator<std::uint64_t>::kHugeFrom / sizeof(std::uint64_t);
  for (std::size_t i = 0; i < n; ++i) large.push_back(i);  // grows across the threshold
  ASSERT_EQ(large.size(), n);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % PageArena::kHugePage, 0u);
  for (std::size_t i = 0; i < n; i += 4099) ASSERT_EQ(large[i], i);
  EXPECT_EQ(large.back(), n - 1);
  void* const data = large.data();
  const std::size_t capacity_bytes = large.capacity() * sizeof(std::uint64_t);
  HugeVector<std::uint64_t>().swap(large);
  EXPECT_FALSE(any_page_mapped(data, capacity_bytes));
}

}  // namespace
}  // namespace rdmesh
