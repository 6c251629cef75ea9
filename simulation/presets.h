// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Named simulation presets of `aat simulate --preset NAME` (issue 3).
//
// `fredrikstad`: a replica of the seed paper's test (Wegmann, section 4 and
// table 3; OEEPE test "Integrated Sensor Orientation"): the Fredrikstad test
// field (Norway, field centre and mapping-frame origin 59.2 N 10.95 E, CRS
// EPSG:32632 with ellipsoidal heights) of 5 km (east) x 6 km (north) with 51
// signalised ground points (7 x 7 jittered grid + 2), gentle relief (60 m
// +- 20 m), a film camera c = 153 mm, 230 x 230 mm (scanned at 12.5 um),
// forward and side overlap 60 %, and three flights (B = air base, A = strip
// spacing, both 0.4 * 230 mm * scale):
//   cal5000   1:5000 (765 m above ground, B = A = 460 m): two east-west
//             strips (y = -230, +230 m, x from -2500 to 2500 m) and two
//             north-south strips (x = -230, +230 m, y from -3000 to 3000 m),
//             each flown twice in opposite directions.
//   cal10000  1:10000 (1530 m, B = A = 920 m): four north-south strips
//             (x = -1380, -460, 460, 1380 m, y from -3000 to 3000 m) and one
//             east-west cross strip (y = 0); the cross strip and the strip at
//             x = -460 m are flown twice in opposite directions.
//   test5000  1:5000: nine north-south strips (x = -1840 ... 1840 m every
//             460 m) and two east-west crossing strips (y = -2500, +2500 m).
// Every strip carries one extra exposure beyond each end of its segment.
// The true system calibration is the seed's table 5 (TrueCalibrationOptions
// defaults), the noise the seed's table 3.
//
// Projects written (simulation/simulation_writer.h): cal5000, cal10000,
// cal_both (both calibration flights in one project) with all 51 ground
// points as control, and test5000 with 49 check points (all but the two
// points nearest the field's SW and NE corners, CheckPointRule).

#include "simulation/block_simulator.h"
#include "simulation/simulation_writer.h"

#include <optional>
#include <string>
#include <vector>

namespace aat {

struct SimulationPreset {
  std::string name;
  std::string description;
  SimulationOptions options;
  std::vector<SimulatedProjectSpec> projects;
  // Rendered images (rendered presets only).
  SimulatedImageOptions images;
};

// The `fredrikstad` preset (see above).
SimulationPreset FredrikstadPreset();

// Splits the GNSS/IMU noise of `options` into a white part and a
// time-correlated first-order Gauss-Markov part (ObservationNoiseOptions)
// with the same total sigma per epoch: GNSS 0.03 m white + 0.095 m
// Gauss-Markov, IMU 2.0 / 2.0 / 3.3 mgon white + 5.1 / 5.1 / 8.3 mgon
// Gauss-Markov (totals 0.1 m and 5.5 / 5.5 / 8.9 mgon, the seed's table 3),
// correlation time 300 s for both: a trajectory whose errors change slowly
// along a strip, as a real GNSS/IMU's do. `aat simulate --trajectory-noise
// gauss-markov`; scripts/reproduce_seed.sh uses it for the DSO tables 6 and
// 7. The adjustment's stochastic model assumes white noise, so the honest-
// precision checks (bench/precision_monte_carlo.cc) use the white default.
void UseGaussMarkovTrajectoryNoise(SimulationOptions* options);

// Rendered presets (issue 3 item 2; the matching path). One project (named
// after the preset) of a single flight of east-west strips flown in
// ALTERNATING directions (strip 1 eastwards, strip 2 westwards, ...; so a
// dy0 is separable from a GNSS shift), forward overlap 70 %, side overlap
// 40 %, over a generated DEM (simulation/terrain.h MakeTerrain, peak-to-peak
// relief 3 % of the flying height, 4-5 m grid) draped with the shipped
// Autzen orthophoto (simulation/texture.h MakeDefaultTexture, centred at the
// origin). The same DEM is SimulationOptions::terrain, so ground points and
// truth/ agree with the rendered images exactly; it is written to
// truth/terrain.tif. Origin 44.058 N 123.068 W (Autzen, Eugene OR), CRS
// EPSG:32610 (UTM 10N, ellipsoidal heights), angles in degrees.
//
// A digital frame camera (certificate: no distortion, principal point at
// the centre) with a 18.4 x 13.8 mm sensor, c = 35 mm, image y' (the short
// side) along the track; ground sampling 0.12 m. True interior corrections
// dc = -12 um, dx0 = +6 um, dy0 = -9 um and lens distortion k1 = -0.02,
// k2 = 0.01, p1 = 1e-4, p2 = -5e-5 (about -2.2 px (small) / -5.4 px
// (rendered) radial at the corners); boresight misalignment 0.1032 /
// 0.0561 / 0.0900 gon (the seed's roll and pitch; the nominal mounting is
// known, so no 161.8 gon yaw), GNSS shift of the seed's table 5. Noise: GCP/ICP image
// measurements 0.3 px (analytic: true projection + noise), GNSS 0.05 m, IMU
// 5.5 / 5.5 / 8.9 mgon; rendered images with sigma 1.5 grey levels of
// Gaussian noise and JPEG quality 92. No simulated tie points (they come
// from matching); truth/ keeps the true EO, calibration and points. Ground
// points: a jittered grid over 80 % of the block's coverage, alternately
// control and check (CheckPointRule::CHECKERBOARD).
//
//   rendered-small  3 strips x 6 images, 1600 x 1200 px of 11.5 um, flying
//                   height 365 m (1:10435), block about 360 x 420 m, relief
//                   11 m, 4 x 3 ground points. For CI.
//   rendered        5 strips x 12 images, 4000 x 3000 px of 4.6 um, flying
//                   height 913 m (1:26087), block about 1550 x 1630 m,
//                   relief 27 m, 6 x 5 ground points; the texture stretched
//                   to 0.55 m texels (1760 m square) so it does not repeat
//                   over the block. The benchmark block.
//   rendered-large  the scaling block (bench/scaling_bench.sh): 10 strips x
//                   20 images by default, any number with RenderedBlockShape
//                   (`aat simulate --strips S --images-per-strip N`),
//                   1000 x 750 px of 11.5 um (the ground sampling and flying
//                   height of rendered-small, a footprint of 120 x 90 m), one
//                   ground point per about 4 x 4 images (at least 3 x 3).
SimulationPreset RenderedSmallPreset();
SimulationPreset RenderedPreset();

// The block of a rendered preset resized: strips, images per strip and the
// image format in pixels (at the preset's pixel pitch, so the ground
// sampling and flying height stay and the footprint follows the format); 0
// keeps the preset's value. The ground-point grid grows with the block:
// ceil(strips / 4) columns and ceil(images per strip / 4) rows, at least the
// preset's.
struct RenderedBlockShape {
  int num_strips = 0;
  int images_per_strip = 0;
  int width_px = 0;
  int height_px = 0;
  bool IsDefault() const {
    return num_strips == 0 && images_per_strip == 0 && width_px == 0 &&
           height_px == 0;
  }
};

// The preset of a name, std::nullopt when unknown. A non-default `shape`
// needs a rendered preset (std::invalid_argument otherwise, and for a
// negative or too small value: at least 1 strip of 2 images, 64 x 48 px).
std::optional<SimulationPreset> MakeSimulationPreset(
    const std::string& name, const RenderedBlockShape& shape = {});
// Names MakeSimulationPreset knows.
std::vector<std::string> SimulationPresetNames();

}  // namespace aat
