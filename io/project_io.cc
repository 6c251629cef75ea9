// SPDX-License-Identifier: BSD-3-Clause
// Placeholder, being implemented.
#include "io/project_io.h"

#include <stdexcept>

namespace aat {
Project LoadProject(const std::string&) { throw std::runtime_error("not implemented"); }
void WriteOrientationTable(const std::string&, const Project&, const std::vector<OrientationRow>&) { throw std::runtime_error("not implemented"); }
std::vector<OrientationRow> ReadOrientationTable(const std::string&, const Project&) { throw std::runtime_error("not implemented"); }
void WriteCalibrationYaml(const std::string&, const Project&, const SystemCalibration&, const CalibrationPrecision*) { throw std::runtime_error("not implemented"); }
SystemCalibration ReadCalibrationYaml(const std::string&, const Project&) { throw std::runtime_error("not implemented"); }
void WriteFileAtomically(const std::string&, const std::string&) { throw std::runtime_error("not implemented"); }
}  // namespace aat
