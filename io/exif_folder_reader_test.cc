// SPDX-License-Identifier: BSD-3-Clause
// FindGeoFileBesideImages and ReadImagesFromExif
// (io/exif_folder_reader.cc) on their own: where an ODM geo.txt is looked
// for, and a folder without JPEGs (folders of tagged JPEGs through
// LoadProject in exif_reader_test.cc and geo_file_test.cc).
#include "io/exif_folder_reader.h"

#include "core/logging.h"
#include "io/project_yaml.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace aat {
namespace {

using ::testing::HasSubstr;

TEST(FindGeoFileBesideImages, ImageFolderThenItsParent) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project/images/readme.txt", "");
  Project project;
  project.images_dir = dir / "project/images/";  // a trailing slash
  std::string geo_path;
  FindGeoFileBesideImages(project, &geo_path);
  EXPECT_EQ(geo_path, "");  // none there
  // ODM's layout: project/geo.txt beside project/images.
  testing::WriteTextFile(dir / "project/geo.txt", "EPSG:4326\n");
  FindGeoFileBesideImages(project, &geo_path);
  EXPECT_EQ(geo_path, dir / "project/geo.txt");
  // One in the image folder itself comes first.
  testing::WriteTextFile(dir / "project/images/geo.txt", "EPSG:4326\n");
  geo_path.clear();
  FindGeoFileBesideImages(project, &geo_path);
  EXPECT_EQ(geo_path, dir / "project/images/geo.txt");
  // A file the project names is kept.
  geo_path = "named.txt";
  FindGeoFileBesideImages(project, &geo_path);
  EXPECT_EQ(geo_path, "named.txt");
}

TEST(ReadImagesFromExif, FolderWithoutJpegs) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "imgs/notes.txt", "");
  testing::WriteTextFile(dir / "imgs/scan.png", "");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\n"
                         "images: imgs\n");
  Project project;
  const ProjectYaml settings = ReadProjectYaml(dir / "project.yaml", &project);
  std::vector<PendingPosition> positions;
  EXPECT_THAT(
      testing::InputErrorOf(
          [&] { ReadImagesFromExif(settings, &project, &positions); }),
      HasSubstr(dir / "project.yaml" +
                ":2: field 'images': no JPEG images in " + dir / "imgs"));
  EXPECT_TRUE(project.images.empty());
}

}  // namespace
}  // namespace aat
