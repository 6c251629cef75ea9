// SPDX-License-Identifier: BSD-3-Clause
#include "io/csv.h"

#include "core/logging.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <locale>
#include <set>
#include <sstream>

namespace aat {

namespace {

std::string_view Trim(std::string_view text) {
  const auto is_blank = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
  };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

}  // namespace

bool ParseFiniteDouble(std::string_view text, double* value) {
  text = Trim(text);
  // std::from_chars accepts no leading '+', which DJI metadata and many CSV
  // exporters write.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty() || text.front() == '+') return false;
  double parsed = 0.0;
  const auto [end, ec] =
      std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  if (!std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

bool ParseInteger(std::string_view text, long long* value) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty() || text.front() == '+') return false;
  long long parsed = 0;
  const auto [end, ec] =
      std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  *value = parsed;
  return true;
}

std::string FormatDouble(double value) {
  if (value == 0.0) value = 0.0;  // write -0 as 0
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  THROW_CHECK(ec == std::errc());
  return std::string(buffer, end);
}

std::string FormatFixed(double value, int digits) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

std::string TrimmedText(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitWhitespace(const std::string& line) {
  std::vector<std::string> tokens;
  std::string token;
  for (const char c : line) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      if (!token.empty()) tokens.push_back(token);
      token.clear();
    } else {
      token.push_back(c);
    }
  }
  if (!token.empty()) tokens.push_back(token);
  return tokens;
}

bool SplitCsvLine(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::string current;
  bool quoted = false;      // inside a quoted section
  bool was_quoted = false;  // the current field had quotes (keep its blanks)
  size_t quoted_size = 0;   // length of the field at its closing quote
  const auto finish = [&]() {
    if (!was_quoted) return std::string(Trim(current));
    // Blanks after the closing quote are not part of the field.
    size_t end = current.size();
    while (end > quoted_size &&
           (current[end - 1] == ' ' || current[end - 1] == '\t' ||
            current[end - 1] == '\r')) {
      --end;
    }
    return current.substr(0, end);
  };
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          current.push_back('"');
          ++i;
        } else {
          quoted = false;
          quoted_size = current.size();
        }
      } else {
        current.push_back(c);
      }
    } else if (c == '"') {
      quoted = true;
      was_quoted = true;
      // Blanks before the opening quote are not part of the field.
      current = std::string(Trim(current));
    } else if (c == ',') {
      fields->push_back(finish());
      current.clear();
      was_quoted = false;
    } else {
      current.push_back(c);
    }
  }
  if (quoted) return false;
  fields->push_back(finish());
  return true;
}

std::string QuoteCsvField(const std::string& field) {
  const bool needs_quotes =
      field.find_first_of(",\"") != std::string::npos ||
      (!field.empty() && (field.front() == ' ' || field.back() == ' '));
  if (!needs_quotes) return field;
  std::string out = "\"";
  for (const char c : field) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
  return out;
}

CsvTable CsvTable::Read(const std::string& path,
                        const std::vector<std::string>& known_columns) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, 0, "", "cannot open the file");
  CsvTable table;
  table.path_ = path;
  std::string line;
  int line_number = 0;
  std::vector<std::string> fields;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) {
      line.erase(0, 3);
    }
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    if (!SplitCsvLine(line, &fields)) {
      ThrowInputError(path, line_number, "", "unterminated quoted field");
    }
    if (table.header_line_ == 0) {
      table.header_line_ = line_number;
      std::set<std::string> seen;
      for (const std::string& name : fields) {
        if (name.empty()) {
          ThrowInputError(path, line_number, "", "empty column name in header");
        }
        if (!seen.insert(name).second) {
          ThrowInputError(path, line_number, name, "column appears twice");
        }
        if (!known_columns.empty() &&
            std::find(known_columns.begin(), known_columns.end(), name) ==
                known_columns.end()) {
          std::string known;
          for (const std::string& k : known_columns) {
            known += (known.empty() ? "" : ", ") + k;
          }
          ThrowInputError(
              path, line_number, name, "unknown column (known: " + known + ")");
        }
      }
      table.columns_ = fields;
      continue;
    }
    if (fields.size() != table.columns_.size()) {
      // Name the first column without a value, or the first extra field.
      const std::string field =
          fields.size() < table.columns_.size()
              ? table.columns_[fields.size()]
              : "#" + std::to_string(table.columns_.size() + 1);
      ThrowInputError(
          path,
          line_number,
          field,
          "wrong number of fields: " + std::to_string(fields.size()) +
              " instead of " + std::to_string(table.columns_.size()) +
              " (header line " + std::to_string(table.header_line_) + ")");
    }
    table.rows_.push_back(fields);
    table.lines_.push_back(line_number);
  }
  if (in.bad()) ThrowInputError(path, line_number, "", "read error");
  if (table.header_line_ == 0) {
    ThrowInputError(path, 0, "", "no header line (the file is empty)");
  }
  return table;
}

int CsvTable::ColumnIndex(const std::string& column) const {
  const auto it = std::find(columns_.begin(), columns_.end(), column);
  return it == columns_.end() ? -1 : static_cast<int>(it - columns_.begin());
}

bool CsvTable::HasColumn(const std::string& column) const {
  return ColumnIndex(column) >= 0;
}

const std::string& CsvTable::Field(size_t row,
                                   const std::string& column) const {
  static const std::string kEmpty;
  THROW_CHECK_LT(row, rows_.size());
  const int index = ColumnIndex(column);
  return index < 0 ? kEmpty : rows_[row][index];
}

std::string CsvTable::GetString(size_t row, const std::string& column) const {
  if (!HasColumn(column)) FailHeader(column, "required column is missing");
  const std::string& text = Field(row, column);
  if (text.empty()) Fail(row, column, "empty, a value is required");
  return text;
}

double CsvTable::GetDouble(size_t row, const std::string& column) const {
  const std::string text = GetString(row, column);
  double value = 0.0;
  if (!ParseFiniteDouble(text, &value)) {
    Fail(row, column, "'" + text + "' is not a finite number");
  }
  return value;
}

long long CsvTable::GetInteger(size_t row, const std::string& column) const {
  const std::string text = GetString(row, column);
  long long value = 0;
  if (!ParseInteger(text, &value)) {
    Fail(row, column, "'" + text + "' is not an integer");
  }
  return value;
}

std::optional<double> CsvTable::GetOptionalDouble(
    size_t row, const std::string& column) const {
  if (IsEmpty(row, column)) return std::nullopt;
  return GetDouble(row, column);
}

void CsvTable::Fail(size_t row,
                    const std::string& column,
                    const std::string& what) const {
  ThrowInputError(path_, row < lines_.size() ? lines_[row] : 0, column, what);
}

void CsvTable::FailHeader(const std::string& column,
                          const std::string& what) const {
  ThrowInputError(path_, header_line_, column, what);
}

}  // namespace aat
