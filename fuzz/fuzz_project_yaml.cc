// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: LoadProject (io/project_io.h) on a folder holding the fuzzed
// project.yaml and three small fixed inputs it may name (those of
// io/project_reader_test.cc): gnss.csv (images a.jpg, b.jpg, c.jpg in UTM
// 32N), gcp.csv (ground points P1, P2) and meas.csv (their measurements).
// Any other file the YAML names is absent.
#include "fuzz/fuzz_util.h"
#include "io/project_io.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

namespace {

void WriteFixtures() {
  WriteScratchFile(
      "project/gnss.csv",
      "image,time,X,Y,Z,roll,pitch,yaw,strip,sigma_X,sigma_Y,sigma_Z\n"
      "a.jpg,0,500000,5316000,1000,0,0,100,1,,,\n"
      "b.jpg,10,500500,5316000,1000,0,0,100,1,0.05,0.05,0.1\n"
      "c.jpg,20,501000,5316100,1010,0.5,-0.5,100,2,,,\n");
  WriteScratchFile("project/gcp.csv",
                   "id,X,Y,Z,sigma_xy,sigma_z,role\n"
                   "P1,500200,5316100,300,0.02,0.03,control\n"
                   "P2,500700,5315900,310,,,check\n");
  WriteScratchFile("project/meas.csv",
                   "image,point,col,row,sigma_px\n"
                   "a.jpg,P1,100,50,0.5\n"
                   "b.jpg,P2,600.25,399.5,\n");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool fixtures_written = (WriteFixtures(), true);
  (void)fixtures_written;
  const std::string path = WriteScratchFile("project/project.yaml", data, size);
  // The errors of the files it names name those files, in the same folder.
  RunReader("project/", [&] { LoadProject(path); });
  return 0;
}
