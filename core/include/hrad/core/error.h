// Errors. Input problems carry the file and line they come from; internal
// invariants are checked by HRAD_ASSERT, which stays on in every build type.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace hrad {

/// Any failure the user can act on: bad input, an impossible option, a limit.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A problem in an input file, located by file and (1-based) line; line 0
/// means the file as a whole.
class InputError : public Error {
  public:
    InputError(std::string file, int line, const std::string& what)
        : Error(line > 0 ? fmt::format("{}:{}: {}", file, line, what)
                         : fmt::format("{}: {}", file, what)),
          file_(std::move(file)),
          line_(line) {}
    const std::string& file() const { return file_; }
    int line() const { return line_; }

  private:
    std::string file_;
    int line_;
};

[[noreturn]] void assertionFailed(const char* expr, const char* file, int line,
                                  const std::string& msg);

}  // namespace hrad

#define HRAD_ASSERT(cond, ...)                                                               \
    do {                                                                                     \
        if (!(cond))                                                                         \
            ::hrad::assertionFailed(#cond, __FILE__, __LINE__, fmt::format("" __VA_ARGS__)); \
    } while (0)
