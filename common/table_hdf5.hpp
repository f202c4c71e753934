#pragma once
// Small RAII and attribute helpers over the HDF5 C API, shared by the table reader (common)
// and writer (tablegen). Internal to the table code.
#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

namespace munsat::h5 {

// Owns one HDF5 identifier and closes it with the right H5?close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
    }
    return *this;
  }
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = -1;
};

// A new HDF5 file in memory (core driver, no backing store; `name` for messages), and the bytes
// of such a file once complete: files are built in memory and written with checked writes
// (common/atomic_file.hpp). Throw std::runtime_error naming `name`.
Handle create_memory_file(const std::string& name);
std::vector<unsigned char> memory_file_image(hid_t file, const std::string& name);

// Turns off HDF5's automatic error-stack printing (we report errors ourselves).
void silence_errors();

// Throw std::runtime_error naming the attribute when it cannot be written.
void write_string_attribute(hid_t obj, const std::string& name, const std::string& value);
void write_double_attribute(hid_t obj, const std::string& name, double value);
void write_int_attribute(hid_t obj, const std::string& name, int value);
// Return false when the attribute is missing or of the wrong class.
bool read_string_attribute(hid_t obj, const std::string& name, std::string& value);
bool read_double_attribute(hid_t obj, const std::string& name, double& value);
bool read_int_attribute(hid_t obj, const std::string& name, int& value);

}  // namespace munsat::h5
