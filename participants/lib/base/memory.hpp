// Heap settings for a real-time process.
//
// glibc serves a large allocation (128 KiB and up by default: a 1280x960 image, its HSV
// copy, a mask) with a fresh mmap and returns it to the kernel on free, so every photo's
// buffers are new pages that fault in on first touch; on this project's virtual machines a
// fault costs microseconds. Measured (`taskset -c 0 vlrr perception eval --scene scenes/scene1.yaml
// --seeds 20`): p50 49.6 -> 10.7 ms per photo, three quarters of the time was page faults.
// keep_heap_mapped() raises the mmap threshold and the trim threshold so that freed memory
// stays in the heap and the next photo reuses the same, already mapped pages.
#pragma once

namespace vlrr {

// Call once at start-up, before the first large allocation. Returns false if glibc refused.
bool keep_heap_mapped();

}  // namespace vlrr
