// One error type for user and I/O errors. Its message is what the user sees, in the form
//   FILE:LINE: key: what is wrong, what is expected
// (parts that do not apply are left out). Programmer errors use assert().
#pragma once

#include <stdexcept>
#include <string>

namespace shiprk {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// An error located in an input file.
  Error(const std::string& file, int line, const std::string& key, const std::string& what)
      : std::runtime_error(format(file, line, key, what)) {}

  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& what) {
    std::string s;
    if (!file.empty()) s += file + ":";
    if (line > 0) s += std::to_string(line) + ":";
    if (!s.empty()) s += " ";
    if (!key.empty()) s += key + ": ";
    return s + what;
  }
};

/// A write failed (full disk, I/O error, quota, a folder that cannot be written): the message
/// names the file. The `shiprk` command exits with status 4 on it.
class WriteError : public Error {
 public:
  explicit WriteError(const std::string& message) : Error(message) {}
};

}  // namespace shiprk
