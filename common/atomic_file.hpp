#pragma once
// Whole files written so that a reader sees either the old file or the complete new one: the bytes
// go to PATH.tmp in the same directory, every write and the fsync are checked, then PATH.tmp is
// renamed to PATH and the directory synced. A process killed at any moment leaves no partial file
// under PATH (at most a stale PATH.tmp). Failures throw IoError naming the file and the system error
// (after removing PATH.tmp).
#include <span>
#include <string>

namespace munsat {

std::string temporary_path_for(const std::string& path);  // PATH.tmp
void write_file_atomically(const std::string& path, std::span<const unsigned char> bytes);

// Writes all of `bytes` to an open descriptor (retrying short writes and EINTR); throws IoError
// naming `file` and the system error.
void write_all(int fd, const void* bytes, std::size_t n, const std::string& file);

}  // namespace munsat
