// munsat._core.Table (a capillary table file and its vectorised lookup) and munsat._core.generate.
//
// Table.query follows `munsat-tablegen query` exactly: each distinct (r, theta, u*, method) gets
// the pair curve of tablegen::query_curve (the slice that covers exactly that point), prepared
// for full-record lookups (PreparedPairCurve: bitwise the command line's record) and cached;
// a point outside the table's axes is an InputError naming the range it lacks (or NaN with
// nan_on_error); gaps follow the documented conventions (ruptured beyond d_rupt: NaN and
// ruptured = True; overlap evaluated at contact; below d_min at d_min). The HDF5 reads happen
// under the table's mutex; the lookups run in parallel without the GIL.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <memory_resource>
#include <mutex>
#include <new>
#include <optional>
#include <tuple>
#include <vector>

#include "common/input_error.hpp"
#include "common/table_reader.hpp"
#include "python/src/array_pool.hpp"
#include "python/src/bindings.hpp"
#include "tablegen/requests.hpp"

namespace munsat::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> to_array(const std::vector<double>& v) {
  py::array_t<double> a(v.size());
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

class Table {
 public:
  explicit Table(const std::string& path) : file_(path) {}
  const TableData& header() const { return file_.header(); }
  const std::string& path() const { return file_.path(); }

  py::dict query(const FlatInput& r, const FlatInput& theta, const FlatInput& ustar, const FlatInput& gap,
                 const std::string& method_name, const std::vector<std::string>& keys, bool nan_on_error,
                 int threads_requested) {
    const interp::Method method = interp::parse_method(method_name);
    const std::size_t n = element_count({&r, &theta, &ustar, &gap});
    const int threads = thread_count(threads_requested);
    PropertyColumns out(n, keys);
    py::array_t<bool> ruptured = pooled_array<bool>({py::ssize_t(n)});
    bool* rupt = ruptured.mutable_data();
    const bool fast = out.force_volume_only();
    FirstError first_error;
    {
      py::gil_scoped_release release;
      auto fail = [&](std::size_t i, const std::exception_ptr& e) {
        out.store_nan(i);
        rupt[i] = false;
        first_error.record_or_nan(i, e, nan_on_error);
      };
#pragma omp parallel num_threads(threads)
      {
        // per thread: the last point's entry, and every entry this thread has seen (the shared
        // cache takes the mutex)
        double last_r = 0, last_theta = 0, last_ustar = 0;
        const Entry* entry = nullptr;
        SeenEntries seen;
        // Blocks of kBlock elements in three passes, so that the cache misses of one element
        // overlap those of the others: find each element's curve (prefetch its first line);
        // test rupture and locate the gap (prefetch the record's lines); evaluate and store.
        const PreparedPairCurve* cur[kBlock];
        PreparedPairCurve::Location at[kBlock];
#pragma omp for schedule(static)
        for (std::size_t b0 = 0; b0 < n; b0 += kBlock) {
          const std::size_t m = std::min(kBlock, n - b0);
          for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = b0 + k;
            cur[k] = nullptr;
            const double ri = r[i], ti = theta[i], ui = ustar[i], g = gap[i];
            if (!std::isfinite(g)) {  // checked first, as the command line does
              fail(i, std::make_exception_ptr(InputError("gap", fmt::format("{}", g), "a finite number (gap / R2)")));
              continue;
            }
            if (!(std::isfinite(ri) && std::isfinite(ti) && std::isfinite(ui))) {
              try {  // throws the command line's InputError (from the header alone, no read)
                tablegen::query_curve(file_, ri, ti, ui, method);
                throw std::logic_error("a non-finite table coordinate was accepted");
              } catch (...) {
                fail(i, std::current_exception());
              }
              entry = nullptr;
              continue;
            }
            if (!entry || ri != last_r || ti != last_theta || ui != last_ustar) {
              const Key key{ri, ti, ui};
              entry = seen.find(key);
              if (!entry) {
                entry = lookup(ri, ti, ui, method);
                if (entry->curve) seen.insert(key, entry);
              }
              last_r = ri, last_theta = ti, last_ustar = ui;
            }
            if (!entry->curve) {
              fail(i, entry->error);
              entry = nullptr;
              continue;
            }
            cur[k] = &*entry->curve;
            cur[k]->prefetch();
          }
          for (std::size_t k = 0; k < m; ++k) {
            const PreparedPairCurve* c = cur[k];
            if (!c) continue;
            const std::size_t i = b0 + k;
            const double g = gap[i];
            rupt[i] = c->ruptured(g);
            if (rupt[i]) {
              out.store_nan(i);
              cur[k] = nullptr;
            } else if (fast) {
              double f, v;
              c->force_volume_star(g, f, v);
              out.store_force_volume(i, f, v);
              cur[k] = nullptr;
            } else {
              at[k] = c->locate(g);
              c->prefetch(at[k]);
            }
          }
          if (fast) continue;
          for (std::size_t k = 0; k < m; ++k)
            if (cur[k]) out.store(b0 + k, cur[k]->properties(at[k]));
        }
      }
    }
    first_error.rethrow();
    py::dict d = out.to_dict();
    d["ruptured"] = ruptured;
    return d;
  }

 private:
  struct Entry {
    std::optional<PreparedPairCurve> curve;  // the full record at any gap, bitwise PairCurve::properties()
    std::exception_ptr error;
  };
  using Key = std::tuple<double, double, double>;
  // The three coordinates' bits mixed by multiply and xor-shift (std::hash<double> hashes the
  // bytes, a third of a lookup's instructions with many pair classes); + 0.0 maps -0.0 to 0.0,
  // which compare equal. Keys are finite.
  struct KeyHash {
    static std::uint64_t bits(double x) {
      x += 0.0;
      std::uint64_t u;
      std::memcpy(&u, &x, sizeof u);
      return u;
    }
    static std::size_t mix(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
      std::uint64_t h = a * 0x9e3779b97f4a7c15ull;
      h = (h ^ (h >> 29) ^ b) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 32) ^ c) * 0x94d049bb133111ebull;
      return static_cast<std::size_t>(h ^ (h >> 31));
    }
  };
  // Elements per block of the query loop (its prefetched lines stay within L1).
  static constexpr std::size_t kBlock = 32;
  // A thread's entries by key: open addressing (linear probing) over the keys' bits, one slot
  // (32 bytes) per probe.
  class SeenEntries {
   public:
    SeenEntries() : slots_(64) {}
    const Entry* find(const Key& k) const {
      const Slot want = slot(k, nullptr);
      for (std::size_t h = hash(want) & mask();; h = (h + 1) & mask()) {
        const Slot& s = slots_[h];
        if (!s.entry) return nullptr;
        if (s.a == want.a && s.b == want.b && s.c == want.c) return s.entry;
      }
    }
    void insert(const Key& k, const Entry* e) {
      if (2 * (size_ + 1) > slots_.size()) {
        std::vector<Slot> old(2 * slots_.size());
        old.swap(slots_);
        for (const Slot& s : old)
          if (s.entry) place(s);
      }
      place(slot(k, e));
      ++size_;
    }

   private:
    struct Slot {
      std::uint64_t a = 0, b = 0, c = 0;
      const Entry* entry = nullptr;
    };
    static Slot slot(const Key& k, const Entry* e) {
      return {KeyHash::bits(std::get<0>(k)), KeyHash::bits(std::get<1>(k)), KeyHash::bits(std::get<2>(k)), e};
    }
    static std::size_t hash(const Slot& s) { return KeyHash::mix(s.a, s.b, s.c); }
    std::size_t mask() const { return slots_.size() - 1; }
    void place(const Slot& s) {
      std::size_t h = hash(s) & mask();
      while (slots_[h].entry) h = (h + 1) & mask();
      slots_[h] = s;
    }
    std::vector<Slot> slots_;
    std::size_t size_ = 0;
  };
  // The entry of one point: its curve (built once, under the mutex: HDF5 reads are not
  // thread-safe) or the error that building it gave; entries stay in the cache (stable
  // addresses). r, theta, u* must be finite (a non-finite one is refused by query_curve before
  // any read: see query()).
  const Entry* lookup(double r, double theta, double ustar, interp::Method method) {
    std::lock_guard<std::mutex> lk(mutex_);
    const auto key = std::make_tuple(r, theta, ustar, int(method));
    auto it = cache_.find(key);
    if (it != cache_.end()) return &it->second;
    Entry& e = cache_[key];
    try {
      e.curve.emplace(tablegen::query_curve(file_, r, theta, ustar, method), &curves_);
    } catch (...) {
      e.error = std::current_exception();
    }
    return &e;
  }
  // Memory in 2 MB pages for the cache (the prepared curves and the map's nodes): with many pair
  // classes, a lookup's lines then sit in a few huge pages instead of thousands of small ones
  // among the heap's other allocations (each class also builds a ~150 KB slice).
  class HugePageChunks : public std::pmr::memory_resource {
    void* do_allocate(std::size_t bytes, std::size_t align) override {
      void* p = allocate_huge_pages(bytes, align);
      if (!p) throw std::bad_alloc();
      return p;
    }
    void do_deallocate(void* p, std::size_t, std::size_t) override { std::free(p); }
    bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
  };
  TableFile file_;
  std::mutex mutex_;  // guards file_, curves_ and cache_
  HugePageChunks pages_;
  std::pmr::monotonic_buffer_resource curves_{std::size_t(2) << 20, &pages_};
  std::pmr::map<std::tuple<double, double, double, int>, Entry> cache_{&curves_};
};

py::dict generate(const std::string& spec, const std::string& out, bool progress, int threads) {
  tablegen::GenerateOptions opt;
  opt.threads = threads;
  opt.progress = progress;
  tablegen::GeneratedTable g;
  {
    py::gil_scoped_release release;
    g = tablegen::generate_table_file(spec, out, opt);
  }
  const auto& s = g.summary;
  py::dict d;
  d["spec"] = spec;
  d["path"] = out;
  d["material"] = g.spec.material;
  d["surface_tension_N_per_m"] = g.spec.surface_tension;
  d["curves"] = s.curves;
  d["bridges"] = s.bridges;
  d["invalid_points"] = s.invalid_points;
  d["curves_above_contact"] = s.curves_above_contact;
  d["solves"] = s.solves;
  d["seconds"] = s.seconds;
  d["threads"] = s.threads;
  d["worst_identity_residual"] = s.worst_identity_residual;
  d["problem_curves"] = s.problem_curves;
  d["problems"] = s.problems;
  return d;
}

}  // namespace

void register_tables(py::module_& m) {
  py::class_<Table>(m, "Table")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("path", &Table::path)
      .def_property_readonly("material", [](const Table& t) { return t.header().meta.material; })
      .def_property_readonly("surface_tension_N_per_m", [](const Table& t) { return t.header().meta.surface_tension; })
      .def_property_readonly("rel_tol", [](const Table& t) { return t.header().meta.rel_tol; })
      .def_property_readonly("spec_toml", [](const Table& t) { return t.header().meta.spec_toml; })
      .def_property_readonly("generator_version", [](const Table& t) { return t.header().meta.generator_version; })
      .def_property_readonly("schema_version", [](const Table& t) { return t.header().meta.schema_version; })
      .def_property_readonly("worst_identity_residual",
                             [](const Table& t) { return t.header().meta.worst_identity_residual; })
      .def_property_readonly("derivatives", [](const Table& t) { return t.header().meta.derivatives; })
      .def_property_readonly("ustar", [](const Table& t) { return to_array(t.header().ustar); })
      .def_property_readonly("theta_deg", [](const Table& t) { return to_array(t.header().theta_deg); })
      .def_property_readonly("r", [](const Table& t) { return to_array(t.header().r); })
      .def_property_readonly("s", [](const Table& t) { return to_array(t.header().s); })
      .def(
          "query",
          [](Table& t, const Array& r, const Array& theta, const Array& ustar, const Array& gap,
             const std::string& method, const std::vector<std::string>& keys, bool nan_on_error, int threads) {
            const FlatInput fr(r), ft(theta), fu(ustar), fg(gap);
            return t.query(fr, ft, fu, fg, method, keys, nan_on_error, threads);
          },
          py::arg("r"), py::arg("theta_deg"), py::arg("ustar"), py::arg("gap"), py::arg("method"),
          py::arg("quantities"), py::arg("nan_on_error"), py::arg("threads"));
  m.def("_pooled_free_bytes", &pooled_free_bytes, "bytes of output-array blocks kept for reuse (array_pool.hpp)");
  m.def("generate", &generate, py::arg("spec_path"), py::arg("out_path"), py::arg("progress"), py::arg("threads"));
}

}  // namespace munsat::python
