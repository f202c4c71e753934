// Reusable blocks of 2 MB pages for large output arrays (array_pool.hpp).
#include "python/src/array_pool.hpp"

#include <sys/mman.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <new>

namespace munsat::python {

namespace {

constexpr std::size_t kPage = std::size_t(2) << 20;

struct Block {
  void* data;
  std::size_t bytes;  // a multiple of kPage
};

class BlockPool {
 public:
  Block acquire(std::size_t bytes) {
    bytes = (bytes + kPage - 1) / kPage * kPage;
    {
      std::lock_guard<std::mutex> lk(mutex_);
      auto it = free_.find(bytes);
      if (it != free_.end()) {
        Block b{it->second, bytes};
        free_.erase(it);
        free_bytes_ -= bytes;
        return b;
      }
    }
    void* p = std::aligned_alloc(kPage, bytes);
    if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without it, small pages
#endif
    return {p, bytes};
  }
  void release(const Block& b) {
    {
      std::lock_guard<std::mutex> lk(mutex_);
      // the newest block stays; older ones of other sizes go first when the list is full
      while (free_bytes_ + b.bytes > kMaxCachedBytes && !free_.empty()) {
        auto it = free_.begin();
        std::free(it->second);
        free_bytes_ -= it->first;
        free_.erase(it);
      }
      if (b.bytes <= kMaxCachedBytes) {
        free_.emplace(b.bytes, b.data);
        free_bytes_ += b.bytes;
        return;
      }
    }
    std::free(b.data);
  }
  std::size_t free_bytes() {
    std::lock_guard<std::mutex> lk(mutex_);
    return free_bytes_;
  }

 private:
  std::mutex mutex_;
  std::multimap<std::size_t, void*> free_;  // by size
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

}  // namespace munsat::python
