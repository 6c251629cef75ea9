// SPDX-License-Identifier: BSD-3-Clause
#include "io/yaml_utils.h"

#include "core/logging.h"
#include "io/csv.h"

#include <algorithm>
#include <fstream>

namespace aat {

YAML::Node YamlReader::Load() const {
  std::ifstream in(path_, std::ios::binary);
  if (!in) ThrowInputError(path_, 0, "", "cannot open the file");
  try {
    YAML::Node root = YAML::Load(in);
    if (!root.IsDefined() || root.IsNull()) {
      ThrowInputError(path_, 0, "", "the file is empty");
    }
    return root;
  } catch (const YAML::Exception& e) {
    ThrowInputError(path_,
                    e.mark.line >= 0 ? e.mark.line + 1 : 0,
                    "",
                    "not valid YAML: " + e.msg);
  }
}

int YamlReader::LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

void YamlReader::Fail(const YAML::Node& node,
                      const std::string& field,
                      const std::string& what) const {
  ThrowInputError(path_, LineOf(node), field, what);
}

void YamlReader::CheckMap(const YAML::Node& node,
                          const std::string& field,
                          std::initializer_list<const char*> allowed) const {
  if (!node.IsMap()) Fail(node, field, "expected a map of keys");
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) Fail(it->first, field, "a key must be a string");
    const std::string key = it->first.Scalar();
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&key](const char* name) {
          return key == name;
        });
    if (!known) {
      std::string names;
      for (const char* name : allowed) {
        names += (names.empty() ? "" : ", ") + std::string(name);
      }
      Fail(it->first,
           field.empty() ? key : field + "." + key,
           "unknown key (known: " + names + ")");
    }
  }
}

YAML::Node YamlReader::Require(const YAML::Node& node,
                               const std::string& key,
                               const std::string& field) const {
  const YAML::Node child = node[key];
  if (!child.IsDefined() || child.IsNull()) {
    Fail(node, field, "required key is missing");
  }
  return child;
}

std::string YamlReader::String(const YAML::Node& node,
                               const std::string& field) const {
  if (!node.IsScalar()) Fail(node, field, "expected a single value");
  return node.Scalar();
}

double YamlReader::Double(const YAML::Node& node,
                          const std::string& field) const {
  const std::string text = String(node, field);
  double value = 0.0;
  if (!ParseFiniteDouble(text, &value)) {
    Fail(node, field, "'" + text + "' is not a finite number");
  }
  return value;
}

double YamlReader::PositiveDouble(const YAML::Node& node,
                                  const std::string& field) const {
  const double value = Double(node, field);
  if (!(value > 0.0)) Fail(node, field, "must be > 0");
  return value;
}

double YamlReader::NonNegativeDouble(const YAML::Node& node,
                                     const std::string& field) const {
  const double value = Double(node, field);
  if (!(value >= 0.0)) Fail(node, field, "must be >= 0");
  return value;
}

long long YamlReader::Integer(const YAML::Node& node,
                              const std::string& field) const {
  const std::string text = String(node, field);
  long long value = 0;
  if (!ParseInteger(text, &value)) {
    Fail(node, field, "'" + text + "' is not an integer");
  }
  return value;
}

Eigen::VectorXd YamlReader::Vector(const YAML::Node& node,
                                   const std::string& field,
                                   int size) const {
  if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
    Fail(
        node, field, "expected a list of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd values(size);
  for (int i = 0; i < size; ++i) {
    values[i] = Double(node[i], field + "[" + std::to_string(i) + "]");
  }
  return values;
}

Eigen::MatrixXd YamlReader::Matrix(const YAML::Node& node,
                                   const std::string& field,
                                   int rows,
                                   int cols) const {
  if (!node.IsSequence() || static_cast<int>(node.size()) != rows) {
    Fail(node,
         field,
         "expected " + std::to_string(rows) + " rows of " +
             std::to_string(cols) + " numbers");
  }
  Eigen::MatrixXd values(rows, cols);
  for (int r = 0; r < rows; ++r) {
    values.row(r) = Vector(node[r], field + "[" + std::to_string(r) + "]", cols)
                        .transpose();
  }
  return values;
}

std::string YamlFlowSequence(const Eigen::VectorXd& values) {
  std::string out = "[";
  for (int i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += FormatDouble(values[i]);
  }
  return out + "]";
}

std::string YamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

}  // namespace aat
