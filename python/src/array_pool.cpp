// Reusable blocks of 2 MB pages for large output arrays (array_pool.hpp).
#include "python/src/array_pool.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <list>
#include <mutex>
#include <new>
#include <vector>

namespace munsat::python {

namespace {

constexpr std::size_t kPage = std::size_t(2) << 20;

std::size_t rounded(std::size_t bytes) { return (bytes + kPage - 1) / kPage * kPage; }

struct Block {
  void* data;
  std::size_t bytes;  // a multiple of kPage
};

// Free blocks, newest first; when the list would exceed kMaxCachedBytes the oldest go back to
// the system. A few hundred entries at most (blocks of 4 MiB and more): a linear search.
class BlockPool {
 public:
  Block acquire(std::size_t bytes) {
    bytes = rounded(bytes);
    {
      std::lock_guard<std::mutex> lk(mutex_);
      for (auto it = free_.begin(); it != free_.end(); ++it)
        if (it->bytes == bytes) {
          const Block b = *it;
          free_.erase(it);
          free_bytes_ -= bytes;
          return b;
        }
    }
    void* p = allocate_huge_pages(bytes);
    if (!p) {  // the free blocks of other sizes go back to the system first, then one more try
      trim();
      p = allocate_huge_pages(bytes);
    }
    if (!p) throw std::bad_alloc();  // MemoryError in Python
    return {p, bytes};
  }
  void release(const Block& b) {
    if (b.bytes > kMaxCachedBytes) {
      std::free(b.data);
      return;
    }
    std::vector<void*> evicted;
    {
      std::lock_guard<std::mutex> lk(mutex_);
      free_.push_front(b);
      free_bytes_ += b.bytes;
      while (free_bytes_ > kMaxCachedBytes) {
        evicted.push_back(free_.back().data);
        free_bytes_ -= free_.back().bytes;
        free_.pop_back();
      }
    }
    for (void* p : evicted) std::free(p);
  }
  void trim() {
    std::list<Block> all;
    {
      std::lock_guard<std::mutex> lk(mutex_);
      all.swap(free_);
      free_bytes_ = 0;
    }
    for (const Block& b : all) std::free(b.data);
  }
  std::size_t free_bytes() {
    std::lock_guard<std::mutex> lk(mutex_);
    return free_bytes_;
  }

 private:
  std::mutex mutex_;
  std::list<Block> free_;
  std::size_t free_bytes_ = 0;
};

// Never destroyed: arrays may outlive every static object at interpreter exit.
BlockPool& pool() {
  static BlockPool* p = new BlockPool;
  return *p;
}

}  // namespace

template <class T>
py::array_t<T> pooled_array(const std::vector<py::ssize_t>& shape) {
  std::size_t count = 1;
  for (py::ssize_t s : shape) count *= static_cast<std::size_t>(s);
  const std::size_t bytes = count * sizeof(T);
  if (bytes < kMinPooledBytes) return py::array_t<T>(shape);
  Block* b = new Block(pool().acquire(bytes));
  py::capsule owner(b, [](void* p) {
    Block* blk = static_cast<Block*>(p);
    pool().release(*blk);
    delete blk;
  });
  return py::array_t<T>(shape, static_cast<T*>(b->data), owner);
}

template py::array_t<double> pooled_array<double>(const std::vector<py::ssize_t>&);
template py::array_t<bool> pooled_array<bool>(const std::vector<py::ssize_t>&);

std::size_t pooled_free_bytes() { return pool().free_bytes(); }

void* allocate_huge_pages(std::size_t& bytes, std::size_t align) {
  bytes = rounded(bytes);
  void* p = std::aligned_alloc(std::max(align, kPage), bytes);
#ifdef MADV_HUGEPAGE
  if (p) madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without it, small pages
#endif
  return p;
}

}  // namespace munsat::python
