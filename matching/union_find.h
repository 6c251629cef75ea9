// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>
#include <vector>

namespace aat {

// Disjoint sets of the elements 0 .. size()-1 with path halving; the caller
// joins two roots by parent()[b] = a (it decides which root survives, e.g.
// after its own conflict test). Used by the track building (tracks.h) and
// the track completion's merges (track_completion.h).
class UnionFind {
 public:
  UnionFind() = default;
  explicit UnionFind(int n) {
    for (int i = 0; i < n; ++i) Add();
  }
  int Add() {
    parent_.push_back(static_cast<int>(parent_.size()));
    return parent_.back();
  }
  int Find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  size_t size() const { return parent_.size(); }
  std::vector<int>& parent() { return parent_; }

 private:
  std::vector<int> parent_;
};

}  // namespace aat
