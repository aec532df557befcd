#include "participants/lib/base/memory.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>

namespace vlrr {
namespace {

// A photo-sized buffer comes from the heap, not from its own mmap (which glibc would
// unmap on free, so that the next photo faults its pages in again), and its pages stay
// mapped after free: the next buffer of that size is served without growing the heap.
TEST(Memory, GivenKeepHeapMappedWhenPhotoSizedBuffersComeAndGoThenHeapServesThemWithoutMmap) {
  ASSERT_TRUE(keep_heap_mapped());
  constexpr std::size_t kPhoto = 1280 * 960 * 3;
  const struct mallinfo2 before = mallinfo2();
  void* a = std::malloc(kPhoto);
  ASSERT_NE(a, nullptr);
  std::memset(a, 1, kPhoto);
  const struct mallinfo2 held = mallinfo2();
  EXPECT_EQ(held.hblks, before.hblks) << "served by its own mmap";
  std::free(a);
  const struct mallinfo2 freed = mallinfo2();
  EXPECT_GE(freed.arena, held.arena) << "the heap was trimmed: the pages went back to the kernel";
  void* b = std::malloc(kPhoto);
  ASSERT_NE(b, nullptr);
  std::memset(b, 2, kPhoto);
  EXPECT_EQ(mallinfo2().arena, freed.arena) << "the second buffer grew the heap instead of reusing the first's pages";
  std::free(b);
}

}  // namespace
}  // namespace vlrr
