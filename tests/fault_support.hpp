#pragma once
// Fault injection for the tests: a tiny file system (a tmpfs where the test may mount one, else a
// file-size limit with SIGXFSZ ignored), byte corruption, killing a program at a given moment.
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace munsat::testing {

inline std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

// A directory that can hold only `bytes` bytes: a tmpfs of that size when mount(2) is allowed
// (tests run as root), else a plain directory, and prefix() then sets a file-size limit of `bytes`
// with SIGXFSZ ignored, so a write beyond it fails with EFBIG as one on a full disk fails with ENOSPC.
class TinyDisk {
 public:
  TinyDisk(const std::filesystem::path& dir, std::size_t bytes) : dir_(dir), bytes_(bytes) {
    std::filesystem::create_directories(dir_);
    const std::string opts = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~TinyDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  TinyDisk(const TinyDisk&) = delete;
  TinyDisk& operator=(const TinyDisk&) = delete;
  const std::filesystem::path& dir() const { return dir_; }
  bool mounted() const { return mounted_; }
  // Put before a command line: nothing on a tmpfs, the file-size limit otherwise.
  std::string prefix() const {
    if (mounted_) return "";
    return "sh -c 'trap \"\" XFSZ; exec \"$0\" \"$@\"' prlimit --fsize=" + std::to_string(bytes_) + " ";
  }

 private:
  std::filesystem::path dir_;
  std::size_t bytes_;
  bool mounted_ = false;
};

// Starts `argv` (stdout/stderr to files), waits `delay`, then SIGKILLs it. Returns true when it was
// killed, false when it had already exited (status in *exit_status).
inline bool kill_after(const std::vector<std::string>& argv, std::chrono::microseconds delay, const std::string& log,
                       int* exit_status = nullptr) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    ::dup2(::fileno(stdout), 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  const auto end = std::chrono::steady_clock::now() + delay;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      if (exit_status) *exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) {
    if (exit_status) *exit_status = WEXITSTATUS(status);
    return false;
  }
  return true;
}

}  // namespace munsat::testing
