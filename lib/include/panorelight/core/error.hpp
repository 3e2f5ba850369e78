// panorelight — errors. The library never calls exit(); it throws pano::Error, which carries
// the file concerned and the exit code a tool maps it to. One scheme for every tool
// (DESIGN.md): 0 ok, 1 bad usage, 2 bad input data, 3 I/O failure, 4 verification failed.
#pragma once
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace pano {

enum class Exit : int { Ok = 0, Usage = 1, BadInput = 2, IO = 3, Verify = 4 };

class Error : public std::runtime_error {
 public:
  Error(Exit code, std::string file, const std::string& what)
      : std::runtime_error(what), code_(code), file_(std::move(file)) {}
  Exit code() const { return code_; }
  // The file the error is about ("" when it concerns no file, e.g. an option value).
  const std::string& file() const { return file_; }

 private:
  Exit code_;
  std::string file_;
};

// Shorthands: throw_input(file, "accessor {} out of range", 7).
template <typename... A>
[[noreturn]] void throw_input(const std::string& file, fmt::format_string<A...> f, A&&... a) {
  throw Error(Exit::BadInput, file, fmt::format(f, std::forward<A>(a)...));
}
template <typename... A>
[[noreturn]] void throw_io(const std::string& file, fmt::format_string<A...> f, A&&... a) {
  throw Error(Exit::IO, file, fmt::format(f, std::forward<A>(a)...));
}
template <typename... A>
[[noreturn]] void throw_usage(fmt::format_string<A...> f, A&&... a) {
  throw Error(Exit::Usage, "", fmt::format(f, std::forward<A>(a)...));
}

}  // namespace pano
