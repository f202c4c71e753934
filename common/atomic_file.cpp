#include "common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "common/exit_status.hpp"
#include "common/input_error.hpp"

namespace munsat {

std::string temporary_path_for(const std::string& path) { return path + ".tmp"; }

void write_all(int fd, const void* bytes, std::size_t n, const std::string& file) {
  const auto* p = static_cast<const unsigned char*>(bytes);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw IoError(file, std::string("write failed: ") + std::strerror(errno));
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void write_file_atomically(const std::string& path, std::span<const unsigned char> bytes) {
  const std::string tmp = temporary_path_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(tmp, std::string("cannot be created: ") + std::strerror(errno));
  try {
    write_all(fd, bytes.data(), bytes.size(), tmp);
    if (::fsync(fd) != 0) throw IoError(tmp, std::string("fsync failed: ") + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw IoError(tmp, std::string("close failed: ") + std::strerror(e));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw IoError(path, "cannot rename " + tmp + " to it: " + std::strerror(e));
  }
  // Make the rename itself durable (best effort: some file systems refuse fsync on a directory).
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

AppendFile::AppendFile(const std::string& path, long long keep) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (keep < 0 ? O_TRUNC : 0), 0644);
  if (fd_ < 0) throw IoError(path, std::string("cannot be opened for writing: ") + std::strerror(errno));
  if (keep >= 0) {
    const off_t end = ::lseek(fd_, 0, SEEK_END);
    if (end < keep) {
      ::close(fd_);
      fd_ = -1;
      throw FileFormatError(path, "length", std::to_string(end) + " bytes, the checkpoint records " +
                                                std::to_string(keep) + ": the file was shortened or replaced");
    }
    if (::ftruncate(fd_, keep) != 0) throw IoError(path, std::string("cannot be truncated: ") + std::strerror(errno));
    size_ = static_cast<unsigned long long>(keep);
  }
  if (::lseek(fd_, static_cast<off_t>(size_), SEEK_SET) < 0)
    throw IoError(path, std::string("seek failed: ") + std::strerror(errno));
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(const std::string& text) {
  write_all(fd_, text.data(), text.size(), path_);
  size_ += text.size();
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace munsat
