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
void write_file_atomically(const std::string& path, const std::string& text);

// A file written by appending (a time series): every write checked (IoError naming the file and the
// system error). keep < 0 starts it empty; keep >= 0 (a resumed run) keeps its first `keep` bytes
// and drops the rest (rows written after the checkpoint the run resumes from), FileFormatError
// when it is shorter.
class AppendFile {
 public:
  AppendFile(const std::string& path, long long keep);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void append(const std::string& text);
  unsigned long long size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  unsigned long long size_ = 0;
};

// Writes all of `bytes` to an open descriptor (retrying short writes and EINTR); throws IoError
// naming `file` and the system error.
void write_all(int fd, const void* bytes, std::size_t n, const std::string& file);

}  // namespace munsat
