// SPDX-License-Identifier: BSD-3-Clause
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace aat::testing {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate =
        fs::temp_directory_path() / ("aat_test_" + std::to_string(rd()));
    if (fs::create_directory(candidate)) {
      path_ = candidate.string();
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void WriteTextFile(const std::string& path, const std::string& text) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string SourceDir() {
  const char* dir = std::getenv("AAT_SOURCE_DIR");
  return dir ? dir : ".";
}

std::string AatExecutable() {
  const char* exe = std::getenv("AAT_EXE");
  return exe ? exe : "aat";
}

std::string SharedDataDir() {
  const fs::path candidate = fs::path(SourceDir()) / ".." / "shared" / "data";
  return fs::is_directory(candidate) ? fs::canonical(candidate).string() : "";
}

std::string SqliteIntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) !=
      SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open";
  }
  std::string result;
  sqlite3_exec(
      db,
      "PRAGMA integrity_check;",
      [](void* out, int, char** values, char**) {
        *static_cast<std::string*>(out) += values[0] ? values[0] : "?";
        return 0;
      },
      &result,
      nullptr);
  sqlite3_close(db);
  return result;
}

int RunCommand(const std::string& command, std::string* output) {
  const std::string full = command + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buffer;
  std::string text;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    text.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

namespace {

const std::regex& NumberPattern() {
  static const std::regex number(R"([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)");
  return number;
}

std::vector<double> Numbers(const std::string& text) {
  std::vector<double> numbers;
  for (auto it =
           std::sregex_iterator(text.begin(), text.end(), NumberPattern());
       it != std::sregex_iterator();
       ++it) {
    // strtod: std::stod throws on a subnormal such as 4.9e-324.
    numbers.push_back(std::strtod(it->str().c_str(), nullptr));
  }
  return numbers;
}

}  // namespace

std::string WithoutNumbers(const std::string& text) {
  return std::regex_replace(text, NumberPattern(), "#");
}

double ExpectSameNumbers(const std::string& a,
                         const std::string& b,
                         double tolerance,
                         const std::string& label) {
  EXPECT_EQ(WithoutNumbers(a), WithoutNumbers(b)) << label;
  const std::vector<double> na = Numbers(a);
  const std::vector<double> nb = Numbers(b);
  EXPECT_EQ(na.size(), nb.size()) << label;
  double worst = 0.0;
  for (size_t i = 0; i < std::min(na.size(), nb.size()); ++i) {
    worst = std::max(worst,
                     std::abs(na[i] - nb[i]) / std::max(1.0, std::abs(na[i])));
  }
  EXPECT_LE(worst, tolerance) << label;
  return worst;
}

}  // namespace aat::testing
