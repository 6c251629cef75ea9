// SPDX-License-Identifier: BSD-3-Clause
#include "fuzz/fuzz_util.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

namespace aat::fuzz {
namespace {

void RemoveScratchDir() {
  std::error_code ignored;
  std::filesystem::remove_all(ScratchDir(), ignored);
}

}  // namespace

const std::string& ScratchDir() {
  // Never destroyed: RemoveScratchDir runs at exit, after static destructors
  // registered later than it.
  static const std::string* const dir = [] {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "aat_fuzz_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("aat fuzz: mkdtemp");
      std::abort();
    }
    std::atexit(RemoveScratchDir);
    return new std::string(pattern);
  }();
  return *dir;
}

const CrsTransformer* ProjectCrs() {
  static const CrsTransformer* const crs = new CrsTransformer("EPSG:32632");
  return crs;
}

std::string WriteScratchFile(const std::string& name,
                             const uint8_t* data,
                             size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::filesystem::create_directories(
      std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data),
            static_cast<std::streamsize>(size));
  if (!out) {
    std::cerr << "aat fuzz: cannot write " << path << "\n";
    std::abort();
  }
  return path;
}

Project SmallProject() {
  static const Project* const small = [] {
    Project* project =
        new Project(OneCameraProject(1000, 800, 10.0, {"a.jpg", "b.jpg"}));
    project->crs = ProjectCrs()->crs();
    project->frame = std::make_shared<MappingFrame>(
        project->crs, Eigen::Vector3d(48.0, 9.0, 0.0));
    project->angle_unit = AngleUnit::DEG;
    GroundPoint point;
    point.point_id = 1;
    point.name = "P1";
    project->ground_points.push_back(point);
    return project;
  }();
  return *small;
}

std::string WriteScratchFile(const std::string& name, const std::string& text) {
  return WriteScratchFile(
      name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

namespace internal {

void Finding(const std::string& kind, const std::string& what) {
  std::cerr << "aat fuzz: finding: " << kind << ": " << what << "\n";
  std::abort();
}

void CheckError(const std::string& input_name, const std::string& what) {
  // To see why a seed is rejected: AAT_FUZZ_VERBOSE=1 <target> <file>.
  static const bool verbose = std::getenv("AAT_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::cerr << "aat fuzz: rejected: " << what << "\n";
  // THROW_CHECK's message is "<source>.cc:<line>: Check failed: ..." (and
  // the input can not write its start; it may well contain the words, as
  // libFuzzer learns them from this very comparison).
  const std::string source = what.substr(0, what.find(':'));
  const auto ends_with = [&](const std::string& suffix) {
    return source.size() >= suffix.size() &&
           source.compare(
               source.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if ((ends_with(".cc") || ends_with(".h")) &&
      what.find(": Check failed") != std::string::npos) {
    Finding("a THROW_CHECK reached by input", what);
  }
  if (what.find(input_name) == std::string::npos) {
    Finding("an error that does not name the input file " + input_name, what);
  }
}

}  // namespace internal
}  // namespace aat::fuzz
