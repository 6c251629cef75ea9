// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ImportColmapDatabase (matching/colmap_import.h) from a COLMAP
// database into a new workspace database, for the project of
// matching/colmap_import_test.cc (camera 1 of 1600 x 1200 px, images a.tif,
// b.tif, c.tif, d.tif). Two forms of input:
//  - the bytes of an SQLite file ("SQLite format 3" header), written as
//    they are;
//  - otherwise SQL run on a fresh database with the COLMAP schema (as
//    matching/database.h creates it), which reaches the importer's checks of
//    rows, blob sizes and ids far more often than mutated file pages. Only
//    reading and writing rows is allowed (no ATTACH, PRAGMA or schema
//    change), and a statement's length and run time are bounded.
#include "fuzz/fuzz_util.h"
#include "matching/colmap_import.h"
#include "matching/database.h"

#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

namespace {

// Rows only: SELECT, INSERT, UPDATE, DELETE, functions and transactions.
int AllowRowsOnly(
    void*, int action, const char*, const char*, const char*, const char*) {
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_INSERT:
    case SQLITE_UPDATE:
    case SQLITE_DELETE:
    case SQLITE_FUNCTION:
    case SQLITE_TRANSACTION:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    default:
      return SQLITE_DENY;
  }
}

// Stops a statement after about 10^6 virtual machine steps (a recursive
// query would run until -timeout).
int StopLongStatements(void* steps) {
  return ++*static_cast<int*>(steps) > 1000;
}

// A fresh database with the COLMAP schema at `path`, then `sql` run on it;
// SQL errors just end the script.
void WriteDatabaseFromSql(const std::string& path, const std::string& sql) {
  std::filesystem::remove(path);
  { Database schema(path); }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) !=
      SQLITE_OK) {
    std::abort();
  }
  sqlite3_limit(db, SQLITE_LIMIT_LENGTH, 1 << 20);
  sqlite3_limit(db, SQLITE_LIMIT_SQL_LENGTH, 1 << 20);
  sqlite3_set_authorizer(db, AllowRowsOnly, nullptr);
  int steps = 0;
  sqlite3_progress_handler(db, 1000, StopLongStatements, &steps);
  sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  sqlite3_close(db);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Project project =
      OneCameraProject(1600, 1200, 35.0, {"a.tif", "b.tif", "c.tif", "d.tif"});
  const char kSqliteHeader[] = "SQLite format 3";
  std::string colmap_path;
  if (size >= sizeof(kSqliteHeader) &&
      std::memcmp(data, kSqliteHeader, sizeof(kSqliteHeader)) == 0) {
    colmap_path = WriteScratchFile("colmap.db", data, size);
  } else {
    colmap_path = ScratchDir() + "/colmap.db";
    WriteDatabaseFromSql(
        colmap_path, std::string(reinterpret_cast<const char*>(data), size));
  }
  const std::string workspace_path = ScratchDir() + "/workspace.db";
  RunReader("colmap.db", [&] {
    ImportColmapDatabase(colmap_path, project, workspace_path);
  });
  return 0;
}
