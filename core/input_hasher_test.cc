// SPDX-License-Identifier: BSD-3-Clause
// InputHasher (core/input_hasher.cc) pinned against values computed without
// it: a second implementation over hand-written bytes, and values computed
// in Python. Workspaces store these hashes; if one of these tests fails,
// every resume would redo its stage.
#include "core/input_hasher.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace aat {
namespace {

// aat's offset basis (core/input_hasher.h): 1469598103934665603, not FNV's
// published 14695981039346656037 (a digit longer), so FNV's own test
// vectors do not apply.
constexpr uint64_t kAatOffsetBasis = 0x14650fb0739d0383ull;

// FNV-1a 64 written out from its definition (Fowler, Noll, Vo): for each
// byte, xor it into the hash, then multiply by the FNV prime modulo 2^64.
uint64_t ReferenceFnv1a64(const std::vector<uint8_t>& bytes) {
  uint64_t hash = kAatOffsetBasis;
  for (const uint8_t byte : bytes) {
    hash ^= byte;
    hash *= 0x100000001b3ull;  // 2^40 + 2^8 + 0xb3
  }
  return hash;
}

TEST(InputHasher, OffsetBasisAndRawBytes) {
  EXPECT_EQ(InputHasher().value(), 1469598103934665603ull);
  EXPECT_EQ(InputHasher().Hex(), "14650fb0739d0383");
  // Computed in Python 3: h = 1469598103934665603; for b in data:
  // h = ((h ^ b) * 0x100000001b3) % 2**64.
  EXPECT_EQ(InputHasher().Add("a", 1).value(), 0x44bd8ad473cd9906ull);
  EXPECT_EQ(InputHasher().Add("foobar", 6).value(), 0x88fad7c0a8ff07f2ull);
  EXPECT_EQ(InputHasher().Add("a", 1).Hex(), "44bd8ad473cd9906");
  EXPECT_EQ(InputHasher().Add("foobar", 6).value(),
            ReferenceFnv1a64({'f', 'o', 'o', 'b', 'a', 'r'}));
}

TEST(InputHasher, ByteLayoutOfEachAdd) {
  // A string is its length as a little-endian int64 and then its bytes.
  EXPECT_EQ(InputHasher().Add(std::string("ab")).value(),
            ReferenceFnv1a64({2, 0, 0, 0, 0, 0, 0, 0, 'a', 'b'}));
  // -3 as int64: two's complement, little endian.
  EXPECT_EQ(InputHasher().Add(int64_t{-3}).value(),
            ReferenceFnv1a64({0xfd, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));
  // 2.5 = 0x4004000000000000 (IEEE-754), little endian.
  EXPECT_EQ(InputHasher().Add(2.5).value(),
            ReferenceFnv1a64({0, 0, 0, 0, 0, 0, 0x04, 0x40}));
  // The length prefix keeps ("ab", "c") apart from ("a", "bc").
  EXPECT_NE(InputHasher().Add(std::string("ab")).Add(std::string("c")).value(),
            InputHasher().Add(std::string("a")).Add(std::string("bc")).value());
}

TEST(InputHasher, PinnedSequence) {
  // A stage's typical inputs: a text, an integer and a number, in order.
  // Computed in Python 3 (loop above) over struct.pack('<q', 7) +
  // b'project' + struct.pack('<q', -3) + struct.pack('<d', 2.5).
  const InputHasher h =
      InputHasher().Add(std::string("project")).Add(int64_t{-3}).Add(2.5);
  EXPECT_EQ(h.value(), 0x2c46ad87248ee987ull);
  EXPECT_EQ(h.Hex(), "2c46ad87248ee987");
}

}  // namespace
}  // namespace aat
