// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Reading YAML files (project.yaml, calibration YAML) with errors that name
// the file, the line (yaml-cpp's Mark, reported 1-based) and the field, as a
// dotted path ("cameras[0].camera_constant_mm"). Scalars are parsed in the
// classic locale with io/csv.h's number parser, so ".nan" and ".inf" are
// rejected like NaN in CSV files.

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>

namespace aat {

class YamlReader {
 public:
  explicit YamlReader(std::string path) : path_(std::move(path)) {}

  // Parses the file; InputError when it cannot be read or is not YAML.
  YAML::Node Load() const;

  const std::string& path() const { return path_; }

  // 1-based line of a node, 0 when unknown.
  static int LineOf(const YAML::Node& node);

  [[noreturn]] void Fail(const YAML::Node& node,
                         const std::string& field,
                         const std::string& what) const;

  // Requires `node` to be a map whose keys are all in `allowed`; an unknown
  // key is an error at the key's line, named "<field>.<key>".
  void CheckMap(const YAML::Node& node,
                const std::string& field,
                std::initializer_list<const char*> allowed) const;
  // The child `key` of map `node`; an error at the map's line when missing.
  YAML::Node Require(const YAML::Node& node,
                     const std::string& key,
                     const std::string& field) const;

  // Typed scalars and sequences. `field` names the value in errors.
  std::string String(const YAML::Node& node, const std::string& field) const;
  double Double(const YAML::Node& node, const std::string& field) const;
  // A number > 0.
  double PositiveDouble(const YAML::Node& node, const std::string& field) const;
  // A number >= 0.
  double NonNegativeDouble(const YAML::Node& node,
                           const std::string& field) const;
  long long Integer(const YAML::Node& node, const std::string& field) const;
  // A sequence of exactly `size` numbers.
  Eigen::VectorXd Vector(const YAML::Node& node,
                         const std::string& field,
                         int size) const;
  Eigen::Vector3d Vector3(const YAML::Node& node,
                          const std::string& field) const {
    return Vector(node, field, 3);
  }
  // A sequence of `rows` sequences of `cols` numbers.
  Eigen::MatrixXd Matrix(const YAML::Node& node,
                         const std::string& field,
                         int rows,
                         int cols) const;

 private:
  std::string path_;
};

// "[a, b, c]" with the shortest exact text of each number.
std::string YamlFlowSequence(const Eigen::VectorXd& values);
// A YAML double-quoted string.
std::string YamlQuoted(const std::string& text);

}  // namespace aat
