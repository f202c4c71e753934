#include "common/table_digest.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "common/exit_status.hpp"
#include "common/input_error.hpp"
#include "common/table_hdf5.hpp"
#include "common/table_schema.hpp"

namespace munsat {
namespace {

using h5::Handle;

struct Crc {
  uLong value = crc32(0L, Z_NULL, 0);
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const Bytef*>(data);
    while (n > 0) {  // crc32 takes a uInt length
      const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
      value = crc32(value, p, chunk);
      p += chunk;
      n -= chunk;
    }
  }
  void add(const std::string& s) {
    const std::uint64_t n = s.size();
    add(&n, sizeof n);
    add(s.data(), s.size());
  }
};

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

// The native (in-memory) type of a file type; variable-length strings are not used by the schema.
Handle native_type(hid_t file_type, const std::string& what) {
  Handle t(H5Tget_native_type(file_type, H5T_DIR_ASCEND));
  if (!t.ok()) fail(what + ": unreadable datatype");
  if (H5Tis_variable_str(t.get()) > 0) fail(what + ": variable-length strings are not part of the table schema");
  return t;
}

void add_extent(Crc& crc, hid_t space, const std::string& what, hssize_t& points) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail(what + ": unreadable dataspace");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0) fail(what + ": unreadable dataspace");
  const std::int64_t r = rank;
  crc.add(&r, sizeof r);
  crc.add(dims.data(), dims.size() * sizeof(hsize_t));
  points = H5Sget_simple_extent_npoints(space);
  if (points < 0) fail(what + ": unreadable dataspace");
}

void add_attributes(Crc& crc, hid_t obj, const std::string& path) {
  H5O_info_t info;
  if (H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS) < 0) fail(path + ": unreadable object header");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.num_attrs; ++k) {
    const ssize_t n = H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (n < 0) fail(path + ": unreadable attribute name");
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    if (path == "/" && name == table_schema::kAttrContentDigest) continue;
    const std::string what = path + " attribute " + name;
    Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
    if (!a.ok()) fail(what + ": cannot be opened");
    Handle ft(H5Aget_type(a.get()));
    if (!ft.ok()) fail(what + ": unreadable datatype");
    Handle mt = native_type(ft.get(), what);
    Handle sp(H5Aget_space(a.get()));
    hssize_t points = 0;
    add_extent(crc, sp.get(), what, points);
    std::vector<unsigned char> buf(static_cast<std::size_t>(points) * H5Tget_size(mt.get()));
    if (!buf.empty() && H5Aread(a.get(), mt.get(), buf.data()) < 0) fail(what + ": unreadable");
    crc.add(path + "@" + name);
    crc.add(buf.data(), buf.size());
  }
}

void add_dataset(Crc& crc, hid_t d, const std::string& path) {
  Handle ft(H5Dget_type(d));
  if (!ft.ok()) fail(path + ": unreadable datatype");
  Handle mt = native_type(ft.get(), path);
  Handle sp(H5Dget_space(d));
  hssize_t points = 0;
  crc.add(path);
  add_extent(crc, sp.get(), path, points);
  std::vector<unsigned char> buf(static_cast<std::size_t>(points) * H5Tget_size(mt.get()));
  if (!buf.empty() && H5Dread(d, mt.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    fail(path + ": unreadable values");
  crc.add(buf.data(), buf.size());
}

constexpr std::string_view kHeaderMagic = "munsat capillary table\n";

std::string header_text(std::uint32_t crc, std::uint64_t n) {
  return std::string(kHeaderMagic) + fmt::format("crc32 {:08x} bytes {}\n", crc, n);
}

// crc32 and length of the file's bytes after the header.
std::pair<std::uint32_t, std::uint64_t> body_checksum(std::ifstream& in) {
  Crc crc;
  std::uint64_t n = 0;
  std::vector<char> buf(1 << 20);
  in.seekg(static_cast<std::streamoff>(kTableHeaderBytes));
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    crc.add(buf.data(), got);
    n += got;
  }
  return {static_cast<std::uint32_t>(crc.value), n};
}

struct Visit {
  std::vector<std::pair<std::string, H5O_type_t>> objects;
};

herr_t collect(hid_t, const char* name, const H5O_info_t* info, void* data) {
  static_cast<Visit*>(data)->objects.emplace_back(name, info->type);
  return 0;
}

}  // namespace

std::string table_content_digest(hid_t file_id) {
  Visit v;
  if (H5Ovisit2(file_id, H5_INDEX_NAME, H5_ITER_INC, collect, &v, H5O_INFO_BASIC) < 0)
    fail("the file's object tree cannot be read");
  std::sort(v.objects.begin(), v.objects.end());
  Crc crc;
  for (const auto& [name, type] : v.objects) {
    const std::string path = name == "." ? "/" : "/" + name;
    Handle obj(H5Oopen(file_id, path.c_str(), H5P_DEFAULT));
    if (!obj.ok()) fail(path + ": cannot be opened");
    crc.add(path);
    if (type == H5O_TYPE_DATASET) add_dataset(crc, obj.get(), path);
    add_attributes(crc, obj.get(), path);
  }
  return fmt::format("crc32:{:08x}", static_cast<std::uint32_t>(crc.value));
}

std::vector<unsigned char> table_file_header(std::span<const unsigned char> hdf5_image) {
  Crc crc;
  crc.add(hdf5_image.data(), hdf5_image.size());
  const std::string text = header_text(static_cast<std::uint32_t>(crc.value), hdf5_image.size());
  std::vector<unsigned char> h(kTableHeaderBytes, 0);
  std::copy(text.begin(), text.end(), h.begin());
  return h;
}

void verify_table_file_checksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path, "file", std::string("cannot be read: ") + std::strerror(errno));
  std::string head(kTableHeaderBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (in.gcount() != static_cast<std::streamsize>(kTableHeaderBytes) || head.rfind(kHeaderMagic, 0) != 0)
    throw FileFormatError(path, "file", "no munsat table header (a foreign or truncated file; expected a table "
                                        "written by munsat-tablegen generate)");
  const auto [crc, n] = body_checksum(in);
  const std::string expected = header_text(crc, n);
  if (head.compare(0, expected.size(), expected) != 0 || head.find_first_not_of('\0', expected.size()) != std::string::npos) {
    const std::string stored = head.substr(kHeaderMagic.size(), head.find('\n', kHeaderMagic.size()) - kHeaderMagic.size());
    throw FileFormatError(path, "file checksum",
                          fmt::format("the header says \"{}\", the content has crc32 {:08x} over {} bytes: the file is "
                                      "corrupted or truncated (regenerate it with munsat-tablegen generate)",
                                      stored.substr(0, 80), crc, n));
  }
}

void reseal_table_file(const std::string& path) {
  std::uint32_t crc = 0;
  std::uint64_t n = 0;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileFormatError(path, "file", "cannot be read");
    std::tie(crc, n) = body_checksum(in);
  }
  const std::string text = header_text(crc, n);
  std::vector<char> h(kTableHeaderBytes, 0);
  std::copy(text.begin(), text.end(), h.begin());
  std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  out.flush();
  if (!out) throw IoError(path, "cannot rewrite the header");
}

}  // namespace munsat
