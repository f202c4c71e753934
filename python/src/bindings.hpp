#pragma once
// Shared pieces of the munsat Python extension (munsat._core): the registration functions of
// each part, flat input arrays, output dicts of NumPy arrays and error collection in parallel loops.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <exception>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "common/bridge_properties.hpp"

namespace munsat::python {

namespace py = pybind11;

void register_errors(py::module_& m);   // errors.cpp
void register_bridges(py::module_& m);  // bridges.cpp: solve, rupture
void register_tables(py::module_& m);   // tables.cpp: Table, generate
void register_runs(py::module_& m);     // runs.cpp: scenes and DEM runs

// A broadcast input: length 1 (the same value for every element) or n (one per element). The
// Python layer (munsat/_arrays.py) broadcasts and flattens; this holds the buffer.
class FlatInput {
 public:
  explicit FlatInput(const py::array_t<double, py::array::c_style | py::array::forcecast>& a)
      : keep_(a), data_(a.data()), step_(a.size() == 1 ? 0 : 1), size_(static_cast<std::size_t>(a.size())) {}
  double operator[](std::size_t i) const { return data_[i * step_]; }
  std::size_t size() const { return size_; }

 private:
  py::array_t<double> keep_;
  const double* data_;
  std::size_t step_;
  std::size_t size_;
};

// The number of elements of a call: the largest input length (each is 1 or that length).
std::size_t element_count(const std::vector<const FlatInput*>& inputs);

// OpenMP threads for a call: threads > 0 as given, otherwise OpenMP's default.
int thread_count(int threads);

// Column arrays of BridgeProperties fields for n elements (scalars [n], tensors [n, 2]), filled
// without the GIL; `keys` selects fields (empty: all, in the order of for_each_field).
class PropertyColumns {
 public:
  PropertyColumns(std::size_t n, const std::vector<std::string>& keys);
  void store(std::size_t i, const BridgeProperties& b);
  void store_nan(std::size_t i);
  // Only F* and V* are wanted (the fast lookup path).
  bool force_volume_only() const;
  void store_force_volume(std::size_t i, double force, double volume);
  py::dict to_dict() const;

 private:
  struct Column {
    std::string key;
    int width;  // 1 or 2
    py::array_t<double> array;
    double* data;
  };
  std::vector<Column> columns_;
  std::vector<double*> field_data_;  // per field of for_each_field, in its order: its column's data or null
  int force_ = -1, volume_ = -1;     // column index, -1 when not selected
  bool all_ = false;                 // every field selected
};

// The error of the lowest element index seen in a parallel loop, rethrown after it.
class FirstError {
 public:
  void record(std::size_t index, std::exception_ptr e) {
    std::lock_guard<std::mutex> lk(mutex_);
    if (index < index_) {
      index_ = index;
      error_ = std::move(e);
    }
  }
  // An element's error in a call with errors="nan" (nan_on_input_error) or "raise": an InputError
  // gives NaN in the first case (returns true); anything else is recorded (returns false).
  bool record_or_nan(std::size_t index, const std::exception_ptr& e, bool nan_on_input_error);
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::size_t index_ = std::numeric_limits<std::size_t>::max();
  std::exception_ptr error_;
};

// Dict of a single bridge with the keys and values of the command line's JSON: floats, and
// [axial, transverse] lists for the tensors.
py::dict bridge_dict(const BridgeProperties& b);

}  // namespace munsat::python
