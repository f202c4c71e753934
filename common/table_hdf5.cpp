#include "common/table_hdf5.hpp"

#include <stdexcept>
#include <vector>

namespace munsat::h5 {

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = -1;
}

Handle create_memory_file(const std::string& name) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.ok() || H5Pset_fapl_core(fapl.get(), 1 << 20, /*backing_store=*/0) < 0)
    throw std::runtime_error("building " + name + " in memory: cannot set up the HDF5 core driver");
  Handle f(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!f.ok()) throw std::runtime_error("building " + name + " in memory: cannot create the file");
  return f;
}

std::vector<unsigned char> memory_file_image(hid_t file, const std::string& name) {
  const auto fail = [&] { throw std::runtime_error("building " + name + " in memory: cannot take the file image"); };
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) fail();
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size <= 0) fail();
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file, image.data(), image.size()) != size) fail();
  return image;
}

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

static void write_attribute(hid_t obj, const std::string& name, hid_t type, const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0 && H5Adelete(obj, name.c_str()) < 0)
    throw std::runtime_error("cannot replace attribute " + name);
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.ok() || H5Awrite(attr.get(), type, data) < 0) throw std::runtime_error("cannot write attribute " + name);
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::string buf = value.empty() ? std::string(1, '\0') : value;
  write_attribute(obj, name, type.get(), buf.data());
}
void write_double_attribute(hid_t obj, const std::string& name, double value) {
  write_attribute(obj, name, H5T_NATIVE_DOUBLE, &value);
}
void write_int_attribute(hid_t obj, const std::string& name, int value) {
  write_attribute(obj, name, H5T_NATIVE_INT, &value);
}

static Handle open_attribute(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) return Handle();
  return Handle(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
}

bool read_string_attribute(hid_t obj, const std::string& name, std::string& value) {
  Handle attr = open_attribute(obj, name);
  if (!attr.ok()) return false;
  Handle type(H5Aget_type(attr.get()));
  if (H5Tget_class(type.get()) != H5T_STRING) return false;
  Handle space(H5Aget_space(attr.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    if (H5Aread(attr.get(), mem.get(), &p) < 0) return false;
    value = p ? p : "";
    H5free_memory(p);
    return true;
  }
  const std::size_t n = H5Tget_size(type.get());
  std::vector<char> buf(n + 1, '\0');
  Handle mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem.get(), n);
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
  if (H5Aread(attr.get(), mem.get(), buf.data()) < 0) return false;
  value.assign(buf.data());
  return true;
}

template <class T>
static bool read_numeric_attribute(hid_t obj, const std::string& name, hid_t mem_type, H5T_class_t cls, T& v) {
  Handle attr = open_attribute(obj, name);
  if (!attr.ok()) return false;
  Handle type(H5Aget_type(attr.get()));
  const H5T_class_t c = H5Tget_class(type.get());
  if (c != cls && !(cls == H5T_FLOAT && c == H5T_INTEGER)) return false;
  Handle space(H5Aget_space(attr.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  return H5Aread(attr.get(), mem_type, &v) >= 0;
}

bool read_double_attribute(hid_t obj, const std::string& name, double& value) {
  return read_numeric_attribute(obj, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, value);
}
bool read_int_attribute(hid_t obj, const std::string& name, int& value) {
  return read_numeric_attribute(obj, name, H5T_NATIVE_INT, H5T_INTEGER, value);
}

}  // namespace munsat::h5
