#pragma once
// One exception type for every bad input: it names the key, the value and what is allowed.
// Programs catch it at main(), print what() and exit with status 2.
#include <stdexcept>
#include <string>

namespace munsat {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& key, const std::string& value, const std::string& allowed)
      : std::runtime_error("invalid " + key + " = " + value + ": " + allowed),
        key_(key), value_(value), allowed_(allowed) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_, value_, allowed_;
};

// A file that exists but is not what it should be (foreign, truncated, wrong schema).
class FileFormatError : public std::runtime_error {
 public:
  FileFormatError(const std::string& file, const std::string& where, const std::string& problem)
      : std::runtime_error(file + ": " + where + ": " + problem), file_(file), where_(where), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, where_, problem_;
};

}  // namespace munsat
