// Flat inputs, thread counts and the column arrays of bridge properties (bindings.hpp).
#include <omp.h>

#include <cmath>
#include <type_traits>

#include "common/input_error.hpp"
#include "python/src/array_pool.hpp"
#include "python/src/bindings.hpp"

namespace munsat::python {

namespace {
template <class T>
constexpr bool is_tensor = std::is_same_v<std::decay_t<T>, AxialTensor>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::size_t element_count(const std::vector<const FlatInput*>& inputs) {
  std::size_t n = 1;
  for (const FlatInput* in : inputs) {
    if (in->size() == 0) return 0;
    if (in->size() != 1) n = in->size();
  }
  for (const FlatInput* in : inputs)
    if (in->size() != 1 && in->size() != n)
      throw std::invalid_argument("inputs of different lengths (broadcast them first)");
  return n;
}

int thread_count(int threads) {
  if (threads < 0) throw InputError("threads", std::to_string(threads), "allowed threads >= 1, or None (all cores)");
  return threads > 0 ? threads : omp_get_max_threads();
}

PropertyColumns::PropertyColumns(std::size_t n, const std::vector<std::string>& keys) {
  BridgeProperties probe;
  std::vector<std::string> known;
  for_each_field(probe, [&](const char* key, const auto& value) {
    known.emplace_back(key);
    bool wanted = keys.empty();
    for (const auto& k : keys) wanted = wanted || k == key;
    if (!wanted) {
      field_data_.push_back(nullptr);
      return;
    }
    const int width = is_tensor<decltype(value)> ? 2 : 1;
    const auto rows = static_cast<py::ssize_t>(n);
    py::array_t<double> a = width == 1 ? pooled_array<double>({rows}) : pooled_array<double>({rows, py::ssize_t(2)});
    columns_.push_back({key, width, a, a.mutable_data()});
    field_data_.push_back(columns_.back().data);
    if (columns_.back().key == "force") force_ = int(columns_.size()) - 1;
    if (columns_.back().key == "volume") volume_ = int(columns_.size()) - 1;
  });
  all_ = columns_.size() == field_data_.size();
  for (const auto& k : keys) {
    bool found = false;
    for (const auto& c : known) found = found || c == k;
    if (!found) {
      std::string list;
      for (const auto& c : known) list += (list.empty() ? "" : ", ") + c;
      throw InputError("quantities", k, "allowed: " + list);
    }
  }
}

void PropertyColumns::store(std::size_t i, const BridgeProperties& b) {
  if (all_) {  // every field: no test per field
    for_each_field(b, [field = field_data_.data(), i](const char*, const auto& value) mutable {
      double* data = *field++;
      if constexpr (is_tensor<decltype(value)>) {
        data[2 * i] = value.axial;
        data[2 * i + 1] = value.transverse;
      } else {
        data[i] = value;
      }
    });
    return;
  }
  // captured by value: the pointers stay in registers across the stores
  for_each_field(b, [field = field_data_.data(), i](const char*, const auto& value) mutable {
    double* data = *field++;
    if (!data) return;
    if constexpr (is_tensor<decltype(value)>) {
      data[2 * i] = value.axial;
      data[2 * i + 1] = value.transverse;
    } else {
      data[i] = value;
    }
  });
}

void PropertyColumns::store_nan(std::size_t i) {
  for (auto& c : columns_)
    for (int k = 0; k < c.width; ++k) c.data[std::size_t(c.width) * i + std::size_t(k)] = kNaN;
}

bool PropertyColumns::force_volume_only() const {
  return columns_.size() == std::size_t(force_ >= 0) + std::size_t(volume_ >= 0);
}

void PropertyColumns::store_force_volume(std::size_t i, double force, double volume) {
  if (force_ >= 0) columns_[std::size_t(force_)].data[i] = force;
  if (volume_ >= 0) columns_[std::size_t(volume_)].data[i] = volume;
}

py::dict PropertyColumns::to_dict() const {
  py::dict d;
  for (const auto& c : columns_) d[c.key.c_str()] = c.array;
  return d;
}

bool FirstError::record_or_nan(std::size_t index, const std::exception_ptr& e, bool nan_on_input_error) {
  bool input_error = false;
  try {
    std::rethrow_exception(e);
  } catch (const InputError&) {
    input_error = true;
  } catch (...) {
  }
  if (input_error && nan_on_input_error) return true;
  record(index, e);
  return false;
}

py::dict bridge_dict(const BridgeProperties& b) {
  py::dict d;
  for_each_field(b, [&](const char* key, const auto& value) {
    if constexpr (is_tensor<decltype(value)>) {
      py::list l;
      l.append(value.axial);
      l.append(value.transverse);
      d[key] = l;
    } else {
      d[key] = value;
    }
  });
  return d;
}

}  // namespace munsat::python
