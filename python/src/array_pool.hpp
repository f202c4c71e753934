#pragma once
// Output arrays of the vectorised calls (Table.query, solve) in reusable memory.
//
// A column of a few million lookups is tens of MB of fresh anonymous memory: the kernel maps and
// zeroes it page by page on first touch, and frees it again when the array dies (glibc's malloc
// returns blocks of that size to the system). On a call that looks up 2e6 full records (336 MB
// of columns) those page faults cost about as much as the lookups themselves. Columns of at
// least kMinPooledBytes therefore live in blocks of 2 MB pages (MADV_HUGEPAGE) that go back to a
// free list when their array dies and are handed to the next array of the same rounded size,
// already mapped. The free list holds at most kMaxCachedBytes; each array owns its block alone
// (keeping one column alive keeps only that column's memory).
#include <pybind11/numpy.h>

#include <cstddef>
#include <vector>

namespace munsat::python {

namespace py = pybind11;

inline constexpr std::size_t kMinPooledBytes = std::size_t(4) << 20;    // smaller arrays: NumPy's own
inline constexpr std::size_t kMaxCachedBytes = std::size_t(1) << 30;    // free blocks kept for reuse

// A C-contiguous array of `shape` with elements of T (double or bool), uninitialised; the GIL
// must be held.
template <class T>
py::array_t<T> pooled_array(const std::vector<py::ssize_t>& shape);

// Bytes in the free list now (for tests and diagnostics).
std::size_t pooled_free_bytes();

// Memory in 2 MB pages (MADV_HUGEPAGE, advice only): bytes rounded up to whole pages (the
// rounded size written back), aligned to max(align, 2 MB); nullptr when it cannot be had. Free
// with std::free. The pool's blocks and Table's curve cache (tables.cpp) use it.
void* allocate_huge_pages(std::size_t& bytes, std::size_t align = std::size_t(2) << 20);

}  // namespace munsat::python
