// SPDX-License-Identifier: BSD-3-Clause
#include "core/logging.h"

namespace aat {

std::string FormatInputError(const std::string& path,
                             int line,
                             const std::string& field,
                             const std::string& what) {
  std::ostringstream out;
  out << path;
  if (line > 0) out << ":" << line;
  out << ":";
  if (!field.empty()) out << " field '" << field << "':";
  out << " " << what;
  return out.str();
}

void ThrowInputError(const std::string& path,
                     int line,
                     const std::string& field,
                     const std::string& what) {
  throw InputError(FormatInputError(path, line, field, what));
}

namespace internal {
void ThrowCheckFailure(const char* file, int line, const std::string& message) {
  std::ostringstream out;
  out << file << ":" << line << ": " << message;
  throw std::invalid_argument(out.str());
}
}  // namespace internal

}  // namespace aat
