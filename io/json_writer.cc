// SPDX-License-Identifier: BSD-3-Clause
#include "io/json_writer.h"

#include "core/logging.h"

#include <cmath>
#include <cstdio>
#include <locale>
#include <sstream>

namespace aat {

JsonWriter::JsonWriter(std::ostream* out) : out_(out) {}

void JsonWriter::BeforeValue() {
  if (scopes_.empty()) return;
  if (scopes_.back() == Scope::OBJECT) {
    THROW_CHECK_MSG(after_key_, "JSON value inside an object needs a key");
    after_key_ = false;
    return;
  }
  if (!first_.back()) *out_ << ",";
  first_.back() = false;
}

JsonWriter& JsonWriter::BeginObject() {
  BeforeValue();
  *out_ << "{";
  scopes_.push_back(Scope::OBJECT);
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  THROW_CHECK(!scopes_.empty() && scopes_.back() == Scope::OBJECT &&
              !after_key_);
  scopes_.pop_back();
  first_.pop_back();
  *out_ << "}";
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  BeforeValue();
  *out_ << "[";
  scopes_.push_back(Scope::ARRAY);
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  THROW_CHECK(!scopes_.empty() && scopes_.back() == Scope::ARRAY);
  scopes_.pop_back();
  first_.pop_back();
  *out_ << "]";
  return *this;
}

JsonWriter& JsonWriter::Key(const std::string& key) {
  THROW_CHECK(!scopes_.empty() && scopes_.back() == Scope::OBJECT &&
              !after_key_);
  if (!first_.back()) *out_ << ",";
  first_.back() = false;
  *out_ << "\n" << Quote(key) << ":";
  after_key_ = true;
  return *this;
}

std::string JsonWriter::Quote(const std::string& text) {
  std::string quoted = "\"";
  for (const char ch : text) {
    switch (ch) {
      case '"':
        quoted += "\\\"";
        break;
      case '\\':
        quoted += "\\\\";
        break;
      case '\n':
        quoted += "\\n";
        break;
      case '\t':
        quoted += "\\t";
        break;
      case '\r':
        quoted += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", ch);
          quoted += buffer;
        } else {
          quoted += ch;
        }
    }
  }
  return quoted + "\"";
}

JsonWriter& JsonWriter::Value(const std::string& value) {
  BeforeValue();
  *out_ << Quote(value);
  return *this;
}

JsonWriter& JsonWriter::Value(double value) {
  BeforeValue();
  if (!std::isfinite(value)) {
    *out_ << "null";
    return *this;
  }
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(17);
  s << value;
  *out_ << s.str();
  return *this;
}

JsonWriter& JsonWriter::Value(int value) {
  BeforeValue();
  *out_ << std::to_string(value);
  return *this;
}

JsonWriter& JsonWriter::Value(long long value) {
  BeforeValue();
  *out_ << std::to_string(value);
  return *this;
}

JsonWriter& JsonWriter::Value(bool value) {
  BeforeValue();
  *out_ << (value ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  *out_ << "null";
  return *this;
}

JsonWriter& JsonWriter::Value(const Eigen::VectorXd& value) {
  BeginArray();
  for (Eigen::Index i = 0; i < value.size(); ++i) Value(value[i]);
  return EndArray();
}

JsonWriter& JsonWriter::Value(const Eigen::MatrixXd& value) {
  BeginArray();
  for (Eigen::Index r = 0; r < value.rows(); ++r) {
    Value(Eigen::VectorXd(value.row(r).transpose()));
  }
  return EndArray();
}

}  // namespace aat
