// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Error handling of the library (STYLE.md, "Errors and logging"):
//  - THROW_CHECK*: broken invariants and bad arguments. They throw
//    std::invalid_argument carrying file, line and the failed expression, so a
//    test or the CLI sees the error instead of an abort.
//  - CHECK_OPTION*: used inside Options::Check(); logs the violated condition
//    and makes Check() return false.
//  - Expected failures are reported in results, never thrown.

#include <glog/logging.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace aat {

// Error raised for bad input data (a file, a line, a field). The message is
// meant to be shown to the user as is: "file:line: field 'x': reason".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Builds "path:line: field 'name': what" (line and field omitted when 0/empty).
std::string FormatInputError(const std::string& path,
                             int line,
                             const std::string& field,
                             const std::string& what);

// Throws InputError with FormatInputError(...).
[[noreturn]] void ThrowInputError(const std::string& path,
                                  int line,
                                  const std::string& field,
                                  const std::string& what);

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file,
                                    int line,
                                    const std::string& message);
}  // namespace internal

}  // namespace aat

#define THROW_CHECK_MSG(cond, msg)                            \
  do {                                                        \
    if (!(cond)) {                                            \
      std::ostringstream aat_check_stream_;                   \
      aat_check_stream_ << "Check failed: " #cond " " << msg; \
      ::aat::internal::ThrowCheckFailure(                     \
          __FILE__, __LINE__, aat_check_stream_.str());       \
    }                                                         \
  } while (false)

#define THROW_CHECK(cond) THROW_CHECK_MSG(cond, "")
#define THROW_CHECK_OP(a, op, b) \
  THROW_CHECK_MSG((a)op(b), "(" << (a) << " vs. " << (b) << ")")
#define THROW_CHECK_EQ(a, b) THROW_CHECK_OP(a, ==, b)
#define THROW_CHECK_NE(a, b) THROW_CHECK_OP(a, !=, b)
#define THROW_CHECK_LT(a, b) THROW_CHECK_OP(a, <, b)
#define THROW_CHECK_LE(a, b) THROW_CHECK_OP(a, <=, b)
#define THROW_CHECK_GT(a, b) THROW_CHECK_OP(a, >, b)
#define THROW_CHECK_GE(a, b) THROW_CHECK_OP(a, >=, b)

// For Options::Check(): logs and returns false from the enclosing function.
#define CHECK_OPTION(cond)                    \
  do {                                        \
    if (!(cond)) {                            \
      LOG(ERROR) << "Invalid option: " #cond; \
      return false;                           \
    }                                         \
  } while (false)
#define CHECK_OPTION_GT(a, b) CHECK_OPTION((a) > (b))
#define CHECK_OPTION_GE(a, b) CHECK_OPTION((a) >= (b))
#define CHECK_OPTION_LT(a, b) CHECK_OPTION((a) < (b))
#define CHECK_OPTION_LE(a, b) CHECK_OPTION((a) <= (b))
