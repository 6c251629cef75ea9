# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_io
  SRCS
    colmap_model.h colmap_model.cc
    csv.h csv.cc
    csv_position.h csv_position.cc
    exif_folder_reader.h exif_folder_reader.cc
    exif_reader.h exif_reader.cc
    gcp_list.h gcp_list.cc
    geo_file.h geo_file.cc
    gnss_imu_reader.h gnss_imu_reader.cc
    ground_points_reader.h ground_points_reader.cc
    image_measurements_reader.h image_measurements_reader.cc
    json_writer.h json_writer.cc
    project_io.h project_reader.cc orientation_io.cc calibration_io.cc
    project_yaml.h project_yaml.cc
    tie_measurements_io.h tie_measurements_io.cc
    xmp_metadata.h xmp_metadata.cc
    yaml_utils.h yaml_utils.cc
  DEPS
    aat_core
    yaml-cpp
    exiv2lib
)

aat_add_test(NAME io/csv_test SRCS csv_test.cc DEPS aat_io)
aat_add_test(NAME io/exif_reader_test SRCS exif_reader_test.cc
             DEPS aat_io ${OpenCV_LIBS})
aat_add_test(NAME io/colmap_model_test SRCS colmap_model_test.cc DEPS aat_io ${OpenCV_LIBS})
aat_add_test(NAME io/json_writer_test SRCS json_writer_test.cc DEPS aat_io)
aat_add_test(NAME io/gcp_list_test SRCS gcp_list_test.cc DEPS aat_io)
aat_add_test(NAME io/geo_file_test SRCS geo_file_test.cc
             DEPS aat_io ${OpenCV_LIBS})
aat_add_test(NAME io/project_reader_test SRCS project_reader_test.cc
             DEPS aat_io ${GeographicLib_LIBRARIES})
aat_add_test(NAME io/project_yaml_test SRCS project_yaml_test.cc DEPS aat_io)
aat_add_test(NAME io/csv_position_test SRCS csv_position_test.cc DEPS aat_io)
aat_add_test(NAME io/gnss_imu_reader_test SRCS gnss_imu_reader_test.cc DEPS aat_io)
aat_add_test(NAME io/exif_folder_reader_test SRCS exif_folder_reader_test.cc
             DEPS aat_io)
aat_add_test(NAME io/ground_points_reader_test SRCS ground_points_reader_test.cc
             DEPS aat_io)
aat_add_test(NAME io/image_measurements_reader_test
             SRCS image_measurements_reader_test.cc DEPS aat_io)
aat_add_test(NAME io/xmp_metadata_test SRCS xmp_metadata_test.cc DEPS aat_io)
aat_add_test(NAME io/orientation_io_test SRCS orientation_io_test.cc DEPS aat_io)
aat_add_test(NAME io/calibration_io_test SRCS calibration_io_test.cc DEPS aat_io)
aat_add_test(NAME io/tie_measurements_io_test SRCS tie_measurements_io_test.cc
             DEPS aat_io)
