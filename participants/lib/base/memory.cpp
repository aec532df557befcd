#include "participants/lib/base/memory.hpp"

#include <malloc.h>

namespace vlrr {

bool keep_heap_mapped() {
  // 256 MiB: every buffer the stack allocates per photo or per solve stays below it; 1 GiB
  // of free heap may stay mapped (the peak of a process here is far less).
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1;
  return mmap_ok && trim_ok;
}

}  // namespace vlrr
