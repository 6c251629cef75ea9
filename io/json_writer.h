// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A minimal streaming JSON writer for reports (report.json, adjustment.json,
// tiepoints.json). Numbers are written in the classic locale with 17
// significant digits (round-trip exact); non-finite numbers become null.
// Commas are inserted automatically; misuse (a value without a key inside an
// object, unbalanced End*) throws via THROW_CHECK.

#include <Eigen/Core>

#include <ostream>
#include <string>
#include <vector>

namespace aat {

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream* out);

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);

  JsonWriter& Value(const std::string& value);
  JsonWriter& Value(const char* value) { return Value(std::string(value)); }
  JsonWriter& Value(double value);
  JsonWriter& Value(int value);
  JsonWriter& Value(long long value);
  JsonWriter& Value(bool value);
  JsonWriter& Null();
  // A vector or matrix as a (nested, row-major) array.
  JsonWriter& Value(const Eigen::VectorXd& value);
  JsonWriter& Value(const Eigen::MatrixXd& value);
  JsonWriter& Value(const Eigen::Vector3d& value) {
    return Value(Eigen::VectorXd(value));
  }
  JsonWriter& Value(const Eigen::Vector2d& value) {
    return Value(Eigen::VectorXd(value));
  }

  // Escapes a string for JSON (quotes included).
  static std::string Quote(const std::string& text);

 private:
  void BeforeValue();
  enum class Scope { OBJECT, ARRAY };
  std::ostream* out_;
  std::vector<Scope> scopes_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

}  // namespace aat
