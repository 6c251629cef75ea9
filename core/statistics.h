// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Small statistics the reports share: the median, and the histogram of the
// largest intersection angle of tie points (tiepoints.json of the tracks
// stage and the tie-point section of report.json bin alike).

#include <vector>

namespace aat {

// The median of `values` (of an even count, the upper of the two middle
// values); 0 for none.
double Median(std::vector<double> values);

// Counts of `values` in the bins (-inf, e_0], (e_0, e_1], ...,
// (e_{n-1}, inf) of the ascending upper edges `upper_edges`: n + 1 bins.
std::vector<int> BinCounts(const std::vector<double>& values,
                           const std::vector<double>& upper_edges);

// The histogram of the largest intersection angle of tie points, deg.
struct AngleHistogram {
  // Bin upper edges, deg; the last bin (beyond 90) is open.
  std::vector<double> upper_edges_deg = {1, 2, 5, 10, 20, 30, 45, 90};
  std::vector<int> counts;  // upper_edges_deg.size() + 1 bins
  double median_deg = 0.0;
};
AngleHistogram IntersectionAngleHistogram(
    const std::vector<double>& angles_deg);

}  // namespace aat
