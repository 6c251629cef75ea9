// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The hash of a stage's inputs, for the "inputs changed?" checks of the
// resumable stages (matching/workspace.h, pipeline/run_pipeline.cc): a stage
// whose recorded hash equals the hash of its current inputs is not redone.
// Workspaces store these values, so the algorithm and the byte layout of
// each Add must never change: a changed hash makes every resume redo work.

#include <cstddef>
#include <cstdint>
#include <string>

namespace aat {

// FNV-1a 64-bit hash (prime 1099511628211) over the bytes as given, stable
// across runs and platforms (unlike std::hash) on the little-endian
// IEEE-754 machines aat runs on. Its offset basis is 1469598103934665603,
// one digit short of FNV's published 14695981039346656037: kept as it is,
// since the recorded hashes depend on it (core/input_hasher_test.cc pins
// it).
class InputHasher {
 public:
  InputHasher& Add(const void* data, size_t size);
  // The length (an int64_t, as Add(int64_t)) and then the bytes, so that
  // ("ab", "c") and ("a", "bc") differ.
  InputHasher& Add(const std::string& text);
  // The 8 bytes of the double / the integer in memory order.
  InputHasher& Add(double value);
  InputHasher& Add(int64_t value);
  uint64_t value() const { return hash_; }
  // 16 lower-case hex digits.
  std::string Hex() const;

 private:
  uint64_t hash_ = 1469598103934665603ull;
};

}  // namespace aat
