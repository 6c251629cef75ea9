// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A small CSV reader and the number parsing/formatting shared by the io
// readers and writers (docs/project-file.md, "Project files").
//
// Format: UTF-8 (a leading byte-order mark is skipped), `,` separates fields,
// a field may be double-quoted ("a, b" with "" for a quote), surrounding
// blanks of a field are trimmed. Empty lines and lines whose first non-blank
// character is `#` are skipped. The first remaining line is the header naming
// the columns; column order is free. Numbers are parsed and written in the
// classic ("C") locale regardless of the process locale; NaN and infinities
// are rejected.
//
// Every error is an InputError "path:line: field 'column': reason"
// (core/logging.h), with `line` the 1-based line number in the file.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace aat {

// Parses a finite decimal number in the classic locale ("1.5", "-2e3",
// "+0.25"); the whole text must be consumed. Returns false for anything
// else, including "nan", "inf" and an empty string.
bool ParseFiniteDouble(std::string_view text, double* value);
// Parses a decimal integer (optional sign); the whole text must be consumed.
bool ParseInteger(std::string_view text, long long* value);

// Shortest text that reads back as exactly `value` (std::to_chars: locale
// independent, round trip exact). "nan"/"inf" are written as such but never
// accepted by ParseFiniteDouble.
std::string FormatDouble(double value);
// Fixed-point text with `digits` decimals, classic locale.
std::string FormatFixed(double value, int digits);

// `text` without leading and trailing blanks (space, tab, CR, LF).
std::string TrimmedText(const std::string& text);
// The blank-separated tokens of a line (space, tab, CR, LF), e.g. of
// ODM's gcp_list.txt and geo.txt.
std::vector<std::string> SplitWhitespace(const std::string& line);

// Splits one CSV line into trimmed fields (quotes removed). Returns false if
// a quoted field is not closed.
bool SplitCsvLine(const std::string& line, std::vector<std::string>* fields);

// Quotes a field for writing when it contains a comma, a quote or blanks at
// its ends.
std::string QuoteCsvField(const std::string& field);

// A CSV file read into memory, with header-name lookup and typed accessors
// that throw InputError naming file, line and column.
class CsvTable {
 public:
  // Reads `path`. Throws InputError when the file cannot be read, has no
  // header, a column name is empty, repeated or (when `known_columns` is not
  // empty) not in `known_columns`, or a row has a different number of fields
  // than the header.
  static CsvTable Read(const std::string& path,
                       const std::vector<std::string>& known_columns);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  int header_line() const { return header_line_; }
  size_t NumRows() const { return rows_.size(); }
  // 1-based file line of a row.
  int LineOf(size_t row) const { return lines_[row]; }

  bool HasColumn(const std::string& column) const;
  // The trimmed text of a field; "" when the column is absent.
  const std::string& Field(size_t row, const std::string& column) const;
  bool IsEmpty(size_t row, const std::string& column) const {
    return Field(row, column).empty();
  }

  // Typed accessors for a required, non-empty field.
  std::string GetString(size_t row, const std::string& column) const;
  double GetDouble(size_t row, const std::string& column) const;
  long long GetInteger(size_t row, const std::string& column) const;
  // std::nullopt when the column is absent or the field empty; an error when
  // the field is not a finite number.
  std::optional<double> GetOptionalDouble(size_t row,
                                          const std::string& column) const;

  // Throws InputError for a row ("path:line: field 'column': what").
  [[noreturn]] void Fail(size_t row,
                         const std::string& column,
                         const std::string& what) const;
  // Throws InputError for the header line.
  [[noreturn]] void FailHeader(const std::string& column,
                               const std::string& what) const;

 private:
  int ColumnIndex(const std::string& column) const;

  std::string path_;
  int header_line_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

}  // namespace aat
