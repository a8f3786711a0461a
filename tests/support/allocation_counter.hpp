// Heap-allocation counter for the no-allocation tests (house rule 1). Linked into a test binary, it
// interposes malloc, calloc and realloc as counting pass-throughs to glibc's allocator. That sees every
// heap allocation: Eigen and Bullet allocate with malloc, and operator new ends in malloc too. Under
// AddressSanitizer (the dev preset) it counts through the sanitizer's malloc hook instead, which sees the same calls.
#pragma once

namespace jetsim::test {

/// Heap allocations made by the process so far.
long heapAllocations();

}  // namespace jetsim::test
