// SPDX-License-Identifier: BSD-3-Clause
// Faults at every stage of `aat run` (issue 14), on the hand-made block
// (tests/integration/handmade_block.h) with a gross heading error in one
// image, so that the heading check corrects it and the pairs of that image
// are matched again:
//  - SIGKILL at the first and the last kill point of every stage
//    (core/fault_injection.h: each atomic rename and database COMMIT, the
//    points where what a kill leaves on disk changes), then a rerun: every
//    file under a final name after the kill is complete (as the
//    uninterrupted run wrote it), the workspace database passes SQLite's
//    integrity check, the rerun removes the killed run's temporaries and
//    ends with the uninterrupted run's results.
//  - A second `aat run` on a folder in use is refused.
#include "tests/integration/handmade_block.h"
#include "tests/test_utils.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>
#include <opencv2/imgcodecs.hpp>
#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/mount.h>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

std::string Aat() { return testing::AatExecutable(); }

struct KillPoint {
  int n = 0;
  std::string stage, what;
};

// The lines "N<TAB>stage<TAB>what" of an AAT_FAULT_TRACE file.
std::vector<KillPoint> ReadTrace(const std::string& path) {
  std::vector<KillPoint> points;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    KillPoint p;
    std::string n;
    std::getline(fields, n, '\t');
    std::getline(fields, p.stage, '\t');
    std::getline(fields, p.what);
    p.n = std::stoi(n);
    points.push_back(p);
  }
  return points;
}

// Files a run writes whose content depends on the machine's timing (they
// are compared without their numbers) or that are the run's bookkeeping.
bool IsTimed(const std::string& relative) {
  return relative == "summary.yaml" || relative == "report/report.json" ||
         relative == "adjustment/adjustment.json" ||
         relative == "adjustment/summary.txt" ||
         relative == "workspace/tiepoints.json";
}
bool IsGeoPackage(const std::string& relative) {
  return fs::path(relative).extension() == ".gpkg";
}

// The features of a GeoPackage as text, layer by layer in name order: each
// feature's fields and its geometry as WKT (the file itself holds its time
// of writing, and SQLite pages need not be laid out alike).
std::string GeoPackageText(const std::string& path) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> dataset(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
  if (!dataset) return "cannot open " + path;
  std::map<std::string, std::string> layers;
  for (OGRLayer* layer : dataset->GetLayers()) {
    std::string& text = layers[layer->GetName()];
    for (const auto& feature : *layer) {
      for (int i = 0; i < feature->GetFieldCount(); ++i)
        text += std::string(feature->GetFieldAsString(i)) + " ";
      if (const OGRGeometry* g = feature->GetGeometryRef())
        text += g->exportToWkt();
      text += "\n";
    }
  }
  std::string all;
  for (const auto& [name, text] : layers) all += name + "\n" + text;
  return all;
}

bool IsDatabase(const std::string& relative) {
  return relative.rfind("workspace/database.db", 0) == 0;
}
bool IsTemporary(const std::string& filename) {
  return std::regex_match(filename, std::regex(R"(\..+\.tmp-[A-Za-z0-9]{6})"));
}

// Every regular file below `dir`, relative paths.
std::set<std::string> Files(const std::string& dir) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.insert(fs::relative(e.path(), dir).string());
  }
  return files;
}

// `text` with the killed run's folder `out` spelt as the reference's.
std::string AsReference(std::string text,
                        const std::string& out,
                        const std::string& reference) {
  for (size_t at = text.find(out); at != std::string::npos;
       at = text.find(out, at + reference.size())) {
    text.replace(at, out.size(), reference);
  }
  return text;
}

// A file of the killed run against the reference's: timed files the same
// text around the numbers, the others the same numbers within 1e-9 (the
// adjustment's last bits may differ: Ceres orders the parameter blocks of
// an elimination group by their addresses).
struct Comparison {
  bool identical = false;
  double largest_difference = 0.0;  // relative; 0 for timed files
};
Comparison ExpectAsReference(const std::string& out,
                             const std::string& reference,
                             const std::string& file) {
  const auto read = [&](const std::string& path) {
    return IsGeoPackage(file) ? GeoPackageText(path)
                              : testing::ReadTextFile(path);
  };
  const std::string text = AsReference(read(out + "/" + file), out, reference);
  const std::string expected = read(reference + "/" + file);
  Comparison c;
  c.identical = text == expected;
  if (IsTimed(file)) {
    EXPECT_EQ(testing::WithoutNumbers(text), testing::WithoutNumbers(expected))
        << out << ": " << file;
  } else {
    c.largest_difference =
        testing::ExpectSameNumbers(text, expected, 1e-9, out + ": " + file);
  }
  return c;
}

// A small tmpfs of its own (mount(2); root or CAP_SYS_ADMIN): a disk that
// fills up, a file system that turns read-only. Unmounted when destroyed.
class SmallFileSystem {
 public:
  SmallFileSystem(const std::string& dir, int64_t bytes) : dir_(dir) {
    fs::create_directories(dir);
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0) {
      mounted_ = true;
    } else {
      error_ = std::strerror(errno);
    }
  }
  ~SmallFileSystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  // Remounts with `bytes` of room, or read-only.
  bool Remount(int64_t bytes, bool read_only) {
    const std::string options = "size=" + std::to_string(bytes);
    return ::mount("tmpfs",
                   dir_.c_str(),
                   "tmpfs",
                   MS_REMOUNT | (read_only ? MS_RDONLY : 0),
                   options.c_str()) == 0;
  }

 private:
  std::string dir_;
  bool mounted_ = false;
  std::string error_;
};

// The bytes of every file below `dir`.
int64_t FolderBytes(const std::string& dir) {
  int64_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) bytes += static_cast<int64_t>(e.file_size());
  }
  return bytes;
}

class FaultTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (Aat().empty() || !fs::exists(Aat())) return;
    dir_ = new testing::TempDir();
    project_ =
        new std::string(testing::WriteHandMadeBlock(*dir_ / "block",
                                                    /*yaw_error_deg=*/180.0));
    reference_log_ = new std::string();
    reference_rc_ =
        testing::RunCommand("AAT_FAULT_TRACE=" + (*dir_ / "trace.txt") + " " +
                                RunCommandLine(*dir_ / "reference"),
                            reference_log_);
    trace_ = new std::vector<KillPoint>(ReadTrace(*dir_ / "trace.txt"));
    std::istringstream lines(*reference_log_);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("stage ", 0) == 0)
        std::printf("[ reference ] %s\n", line.c_str());
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete project_;
    delete reference_log_;
    delete trace_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "aat executable not built";
    ASSERT_EQ(reference_rc_, 0) << *reference_log_;
  }
  static std::string RunCommandLine(const std::string& out) {
    return Aat() + " run " + *project_ + " --out " + out +
           " --no-html --max-features 2000 " + testing::kHandMadeBlockFlags;
  }
  static std::string Reference() { return *dir_ / "reference"; }
  static void KillAndRerun(const KillPoint& p);

  static testing::TempDir* dir_;
  static std::string* project_;
  static std::string* reference_log_;
  static int reference_rc_;
  static std::vector<KillPoint>* trace_;
};
testing::TempDir* FaultTest::dir_ = nullptr;
std::string* FaultTest::project_ = nullptr;
std::string* FaultTest::reference_log_ = nullptr;
int FaultTest::reference_rc_ = -1;
std::vector<KillPoint>* FaultTest::trace_ = nullptr;

// What a kill left in `out`: every file under a final name as the reference
// wrote it (timed files: the same text around the numbers), the run state a
// subset of the reference's, the database intact. Returns the number of
// files checked.
int ExpectCompleteFiles(const std::string& out, const std::string& reference) {
  const std::set<std::string> reference_files = Files(reference);
  int checked = 0;
  for (const std::string& file : Files(out)) {
    const std::string name = fs::path(file).filename().string();
    if (IsTemporary(name) || name == ".aat.lock") continue;
    if (IsDatabase(file)) {
      if (file == "workspace/database.db") {
        EXPECT_EQ(testing::SqliteIntegrityCheck(out + "/" + file), "ok") << out;
      }
      continue;
    }
    ++checked;
    const std::string text = testing::ReadTextFile(out + "/" + file);
    if (file == "run_state.txt") {
      const std::string all = testing::ReadTextFile(reference + "/" + file);
      std::istringstream lines(text);
      for (std::string line; std::getline(lines, line);) {
        EXPECT_NE(all.find(line + "\n"), std::string::npos)
            << out << ": " << line;
      }
      continue;
    }
    if (!reference_files.count(file)) {
      ADD_FAILURE() << out << ": " << file << " not written by the reference";
      continue;
    }
    (void)ExpectAsReference(out, reference, file);
  }
  return checked;
}

// A run killed at kill point `p`, its files checked, then rerun.
void FaultTest::KillAndRerun(const KillPoint& p) {
  SCOPED_TRACE("kill point " + std::to_string(p.n) + " (" + p.stage + ": " +
               p.what + ")");
  const std::string out = *dir_ / ("killed_" + std::to_string(p.n));
  std::string log;
  testing::RunCommand("AAT_KILL_AT=" + std::to_string(p.n) + " " +
                          RunCommandLine(out) + "; echo \"status $?\"",
                      &log);
  ASSERT_NE(log.find("status 137"), std::string::npos) << "not killed:\n"
                                                       << log;
  const int checked = ExpectCompleteFiles(out, Reference());
  std::string rerun_log;
  ASSERT_EQ(testing::RunCommand(RunCommandLine(out), &rerun_log), 0)
      << rerun_log;
  int temporaries = 0;
  for (const std::string& file : Files(out))
    temporaries += IsTemporary(fs::path(file).filename().string());
  EXPECT_EQ(temporaries, 0) << out;
  int compared = 0, identical = 0;
  double largest = 0.0;
  for (const std::string& file : Files(Reference())) {
    if (IsDatabase(file) || file == ".aat.lock") continue;
    ASSERT_TRUE(fs::exists(out + "/" + file)) << file;
    const Comparison c = ExpectAsReference(out, Reference(), file);
    identical += c.identical;
    largest = std::max(largest, c.largest_difference);
    ++compared;
  }
  std::printf(
      "[ fault   ] %-11s point %3d (%s): killed, %d files complete; rerun: "
      "%d files as uninterrupted (%d byte for byte, largest relative "
      "difference %.1e)\n",
      p.stage.c_str(),
      p.n,
      fs::path(p.what).filename().c_str(),
      checked,
      compared,
      identical,
      largest);
  std::fflush(stdout);
  fs::remove_all(out);
}

TEST_F(FaultTest, KilledAtEveryStageAndRerunGivesTheSameResult) {
  ASSERT_FALSE(trace_->empty()) << "no kill points traced";
  // The heading check corrected img6: its pairs matched again.
  std::set<std::string> stages;
  for (const KillPoint& p : *trace_) stages.insert(p.stage);
  for (const char* stage : {"extract",
                            "pairs",
                            "match",
                            "rematch",
                            "tracks",
                            "orientation",
                            "adjust",
                            "evaluate",
                            "export",
                            "summary"}) {
    EXPECT_TRUE(stages.count(stage))
        << "no kill point in stage " << stage << "\n"
        << *reference_log_;
  }
  // The last point of every stage (its outputs written but the stage not
  // recorded yet) and the first of the stages that write the database
  // image by image and pair by pair.
  std::vector<KillPoint> picks;
  for (size_t i = 0; i < trace_->size(); ++i) {
    const KillPoint& p = (*trace_)[i];
    const bool first = i == 0 || (*trace_)[i - 1].stage != p.stage;
    const bool last =
        i + 1 == trace_->size() || (*trace_)[i + 1].stage != p.stage;
    if (last || (first && (p.stage == "extract" || p.stage == "match")))
      picks.push_back(p);
  }
  std::printf("[ faults  ] %zu kill points in the run, %zu killed at\n",
              trace_->size(),
              picks.size());
  for (const KillPoint& p : picks) {
    try {
      KillAndRerun(p);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "kill point " << p.n << " (" << p.stage << ": " << p.what
                    << "): " << e.what();
    }
  }
}

TEST_F(FaultTest, AFolderInUseIsRefused) {
  const std::string out = *dir_ / "in_use";
  fs::create_directories(out);
  // A process holding the lock (flock(1) of util-linux).
  std::string log;
  const int rc = testing::RunCommand(
      "flock " + out + "/.aat.lock " + RunCommandLine(out), &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_NE(log.find(out + " is in use by another aat process"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(out + "/workspace/database.db"));
}

// A disk that fills up at a third, half and nine tenths of what the run
// writes: a clear error naming the file or database, every file under a
// final name complete, the database intact; with room again, the rerun ends
// with the uninterrupted run's results.
TEST_F(FaultTest, FullDiskIsAnErrorAndTheRerunFinishes) {
  const int64_t needed = FolderBytes(Reference());
  for (const double share : {0.33, 0.5, 0.9}) {
    SCOPED_TRACE("disk of " + std::to_string(share) + " of the run's bytes");
    const std::string mount_point = *dir_ / "full";
    SmallFileSystem disk(mount_point, static_cast<int64_t>(share * needed));
    if (!disk.mounted())
      GTEST_SKIP() << "cannot mount a tmpfs (" << disk.error() << ")";
    const std::string out = mount_point + "/out";
    std::string log;
    EXPECT_NE(testing::RunCommand(RunCommandLine(out), &log), 0) << log;
    const std::smatch error = [&] {
      std::smatch m;
      std::regex_search(log, m, std::regex("aat: error: (.*)"));
      return m;
    }();
    ASSERT_FALSE(error.empty()) << log;
    const std::string message = error[1].str();
    EXPECT_NE(message.find(out + "/"), std::string::npos) << message;
    EXPECT_TRUE(message.find("No space left on device") != std::string::npos ||
                message.find("database or disk is full") != std::string::npos)
        << message;
    const int checked = ExpectCompleteFiles(out, Reference());
    ASSERT_TRUE(disk.Remount(4 * needed, false));
    std::string rerun_log;
    ASSERT_EQ(testing::RunCommand(RunCommandLine(out), &rerun_log), 0)
        << rerun_log;
    for (const std::string& file : Files(Reference())) {
      if (IsDatabase(file) || file == ".aat.lock") continue;
      ASSERT_TRUE(fs::exists(out + "/" + file)) << file;
      (void)ExpectAsReference(out, Reference(), file);
    }
    std::printf(
        "[ fault   ] disk full at %.0f %% of %.1f MB: \"%s\"; %d files "
        "complete; rerun with room: as uninterrupted\n",
        100.0 * share,
        needed / 1e6,
        message.c_str(),
        checked);
  }
}

// A finished run's folder turned read-only: a rerun with --force is refused
// at its first write (the lock) and every file is left as it was.
TEST_F(FaultTest, ReadOnlyOutputFolderIsAnErrorAndNothingChanges) {
  const std::string mount_point = *dir_ / "readonly";
  const int64_t needed = FolderBytes(Reference());
  SmallFileSystem disk(mount_point, 4 * needed);
  if (!disk.mounted())
    GTEST_SKIP() << "cannot mount a tmpfs (" << disk.error() << ")";
  const std::string out = mount_point + "/out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(RunCommandLine(out), &log), 0) << log;
  std::map<std::string, std::string> before;
  for (const std::string& file : Files(out))
    before[file] = testing::ReadTextFile(out + "/" + file);
  ASSERT_TRUE(disk.Remount(4 * needed, true));
  EXPECT_NE(testing::RunCommand(RunCommandLine(out) + " --force", &log), 0)
      << log;
  EXPECT_NE(log.find("aat: error: cannot lock " + out), std::string::npos)
      << log;
  EXPECT_NE(log.find("Read-only file system"), std::string::npos) << log;
  int unchanged = 0;
  for (const std::string& file : Files(out)) {
    EXPECT_EQ(testing::ReadTextFile(out + "/" + file), before[file]) << file;
    ++unchanged;
  }
  EXPECT_EQ(unchanged, static_cast<int>(before.size()));
  std::printf(
      "[ fault   ] read-only output folder: \"%s\"; %d files "
      "unchanged\n",
      log.substr(log.find("aat: error: ")).c_str(),
      unchanged);
}

// Images cut short and garbled mid-folder: named and skipped (the run goes
// on with the others, and says so) on every run until they are mended;
// then extracted and oriented.
TEST_F(FaultTest, CorruptImagesAreNamedAndSkippedUntilMended) {
  const std::string block = *dir_ / "corrupt_block";
  fs::copy(
      fs::path(*project_).parent_path(), block, fs::copy_options::recursive);
  const std::string truncated = block + "/images/img4.png";
  const std::string garbled = block + "/images/img7.png";
  const std::string good4 = testing::ReadTextFile(truncated);
  const std::string good7 = testing::ReadTextFile(garbled);
  testing::WriteTextFile(truncated, good4.substr(0, good4.size() * 2 / 5));
  std::string noise(good7.size(), '\0');
  for (size_t i = 0; i < noise.size(); ++i)
    noise[i] = static_cast<char>((i * 2654435761u) >> 13);
  testing::WriteTextFile(garbled, noise);
  const std::string run = Aat() + " run " + block + "/project.yaml --out " +
                          block + "/out --no-html --max-features 2000 " +
                          testing::kHandMadeBlockFlags;
  for (int attempt = 0; attempt < 2; ++attempt) {
    std::string log;
    ASSERT_EQ(testing::RunCommand(run, &log), 0) << log;
    EXPECT_NE(log.find("image img4.png skipped"), std::string::npos) << log;
    EXPECT_NE(log.find("image img7.png skipped"), std::string::npos) << log;
    EXPECT_NE(log.find("images without features (the run goes on without "
                       "them): img4.png img7.png"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("images oriented: 6 of 8"), std::string::npos) << log;
  }
  testing::WriteTextFile(truncated, good4);
  testing::WriteTextFile(garbled, good7);
  std::string log;
  ASSERT_EQ(testing::RunCommand(run, &log), 0) << log;
  EXPECT_NE(log.find("extract: 2 images extracted"), std::string::npos) << log;
  EXPECT_NE(log.find("images oriented: 8 of 8"), std::string::npos) << log;
  std::printf(
      "[ fault   ] images cut short (img4.png) and garbled "
      "(img7.png): named and skipped on two runs, 6 of 8 oriented; "
      "mended: 8 of 8\n");
}

// The workspace of another project, and one of an older aat, under the
// output folder: refused before anything is written, the database as it was.
TEST_F(FaultTest, ForeignWorkspaceDatabaseIsRefused) {
  const std::string reference_db = Reference() + "/workspace/database.db";
  // Another project: the same images in another folder.
  const std::string other = *dir_ / "other_block";
  fs::copy(
      fs::path(*project_).parent_path(), other, fs::copy_options::recursive);
  const std::string out = *dir_ / "foreign";
  fs::create_directories(out + "/workspace");
  fs::copy_file(reference_db, out + "/workspace/database.db");
  const std::string bytes =
      testing::ReadTextFile(out + "/workspace/database.db");
  std::string log;
  EXPECT_NE(testing::RunCommand(
                Aat() + " run " + other + "/project.yaml --out " + out +
                    " --no-html " + testing::kHandMadeBlockFlags,
                &log),
            0)
      << log;
  EXPECT_NE(log.find("database.db: the workspace of another project"),
            std::string::npos)
      << log;
  EXPECT_EQ(testing::ReadTextFile(out + "/workspace/database.db"), bytes);
  // An older aat's: no workspace record.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((out + "/workspace/database.db").c_str(), &db),
            SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(db, "DROP TABLE aat_workspace;", nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  EXPECT_NE(testing::RunCommand(RunCommandLine(out), &log), 0) << log;
  EXPECT_NE(log.find("database.db: a database with images but without aat's "
                     "workspace record"),
            std::string::npos)
      << log;
  std::printf(
      "[ fault   ] workspace of another project / of an older aat: "
      "refused\n");
}

// Blocks that cannot be triangulated: one image, and images without any
// texture (no features, so no tie points): a clear error, never "success".
TEST_F(FaultTest, BlocksWithoutTiePointsAreErrors) {
  const std::string block = fs::path(*project_).parent_path().string();
  const std::string one = *dir_ / "one_image";
  fs::create_directories(one + "/images");
  fs::copy_file(block + "/images/img1.png", one + "/images/img1.png");
  fs::copy_file(block + "/project.yaml", one + "/project.yaml");
  {
    std::istringstream gnss(testing::ReadTextFile(block + "/gnss.csv"));
    std::string header, first;
    std::getline(gnss, header);
    std::getline(gnss, first);
    testing::WriteTextFile(one + "/gnss.csv", header + "\n" + first + "\n");
  }
  const std::string blank = *dir_ / "blank";
  fs::copy(block, blank, fs::copy_options::recursive);
  for (int i = 1; i <= 8; ++i) {
    cv::imwrite(blank + "/images/img" + std::to_string(i) + ".png",
                cv::Mat(900, 1200, CV_8UC1, cv::Scalar(128)));
  }
  for (const std::string& project : {one, blank}) {
    std::string log;
    EXPECT_NE(testing::RunCommand(
                  Aat() + " run " + project + "/project.yaml --out " + project +
                      "/out --no-html " + testing::kHandMadeBlockFlags,
                  &log),
              0)
        << log;
    EXPECT_NE(log.find("aat: error: " + project +
                       "/out/workspace/tiepoints_image.csv: no tie points"),
              std::string::npos)
        << log;
    EXPECT_EQ(log.find("run: done"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(project + "/out/adjustment/orientation.csv"));
  }
  std::printf(
      "[ unsolvable ] one image; eight images without texture: "
      "\"no tie points\" errors\n");
}

}  // namespace
}  // namespace aat
