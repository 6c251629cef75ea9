// SPDX-License-Identifier: BSD-3-Clause
#include "core/statistics.h"

#include <algorithm>

namespace aat {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

std::vector<int> BinCounts(const std::vector<double>& values,
                           const std::vector<double>& upper_edges) {
  std::vector<int> counts(upper_edges.size() + 1, 0);
  for (double value : values) {
    const auto bin =
        std::lower_bound(upper_edges.begin(), upper_edges.end(), value);
    ++counts[bin - upper_edges.begin()];
  }
  return counts;
}

AngleHistogram IntersectionAngleHistogram(
    const std::vector<double>& angles_deg) {
  AngleHistogram h;
  h.counts = BinCounts(angles_deg, h.upper_edges_deg);
  h.median_deg = Median(angles_deg);
  return h;
}

}  // namespace aat
