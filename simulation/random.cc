// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/random.h"

#include "core/units.h"

#include <cmath>

namespace aat {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

SimulationRng::SimulationRng(uint64_t seed, RandomStream stream)
    : engine_(SplitMix64(seed + static_cast<uint64_t>(stream) *
                                    0x9e3779b97f4a7c15ULL)) {}

double SimulationRng::Uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double SimulationRng::Gaussian() {
  // 1 - Uniform() lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - Uniform();
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

}  // namespace aat
