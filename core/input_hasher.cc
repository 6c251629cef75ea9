// SPDX-License-Identifier: BSD-3-Clause
#include "core/input_hasher.h"

#include <cstdio>

namespace aat {

InputHasher& InputHasher::Add(const void* data, size_t size) {
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash_ ^= bytes[i];
    hash_ *= 1099511628211ull;
  }
  return *this;
}

InputHasher& InputHasher::Add(const std::string& text) {
  const int64_t size = static_cast<int64_t>(text.size());
  Add(size);  // length prefix: ("ab","c") differs from ("a","bc")
  return Add(text.data(), text.size());
}

InputHasher& InputHasher::Add(double value) {
  return Add(&value, sizeof(value));
}

InputHasher& InputHasher::Add(int64_t value) {
  return Add(&value, sizeof(value));
}

std::string InputHasher::Hex() const {
  char buffer[17];
  std::snprintf(buffer,
                sizeof(buffer),
                "%016llx",
                static_cast<unsigned long long>(hash_));
  return buffer;
}

}  // namespace aat
