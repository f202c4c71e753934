#pragma once
// The content digest of a capillary table: zlib's crc32 over every dataset (path, shape, values in
// the native layout of its type) and every attribute (object path, name, value) except the digest
// attribute itself, objects visited in name order. The writer stores it as the root attribute
// table_schema::kAttrContentDigest ("crc32:" and 8 hex digits); the reader recomputes it on open and
// refuses a table whose content does not match (a corrupted or edited file); checkpoints record it
// as the identity of the table a run used. New datasets and attributes are covered without change.
#include <hdf5.h>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace munsat {

// The file checksum: a table file is a 512-byte text header followed by the HDF5 file (HDF5 finds its
// superblock at offset 512). The header reads
//   "munsat capillary table\ncrc32 XXXXXXXX bytes N\n" (zero-padded)
// with the crc32 and length of everything after it, so that a corrupted file is refused before HDF5
// parses a byte of it.
inline constexpr std::size_t kTableHeaderBytes = 512;
std::vector<unsigned char> table_file_header(std::span<const unsigned char> hdf5_image);
// Throws FileFormatError naming the file when the header is missing or the checksum does not match.
void verify_table_file_checksum(const std::string& path);
// Rewrites the header of an existing table file for its current bytes (tools and tests that edit a
// table in place with HDF5). Throws IoError / FileFormatError.
void reseal_table_file(const std::string& path);

// Throws std::runtime_error when an object cannot be read (the reader turns it into FileFormatError).
std::string table_content_digest(hid_t file_id);

}  // namespace munsat
