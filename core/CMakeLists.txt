# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_core
  SRCS
    atomic_file.h atomic_file.cc
    byte_stream.h
    camera.h camera.cc
    colmap_camera.h colmap_camera.cc
    distributed.h distributed.cc
    fault_injection.h fault_injection.cc
    geodesy.h geodesy.cc
    input_hasher.h input_hasher.cc
    logging.h logging.cc
    parallel.h
    rotation.h rotation.cc
    scene.h scene.cc
    sensor_orientation.h sensor_orientation.cc
    statistics.h statistics.cc
    timer.h
    types.h
    units.h units.cc
  DEPS
    Eigen3::Eigen
    glog::glog
    PROJ::proj
    ${GeographicLib_LIBRARIES}
)

aat_add_test(NAME core/atomic_file_test SRCS atomic_file_test.cc DEPS aat_core)
aat_add_test(NAME core/distributed_test SRCS distributed_test.cc DEPS aat_core)
aat_add_test(NAME core/colmap_camera_test SRCS colmap_camera_test.cc DEPS aat_core)
aat_add_test(NAME core/input_hasher_test SRCS input_hasher_test.cc DEPS aat_core)
aat_add_test(NAME core/rotation_test SRCS rotation_test.cc DEPS aat_core)
aat_add_test(NAME core/units_test SRCS units_test.cc DEPS aat_core)
aat_add_test(NAME core/geodesy_test SRCS geodesy_test.cc DEPS aat_core)
aat_add_test(NAME core/camera_test SRCS camera_test.cc DEPS aat_core)
aat_add_test(NAME core/sensor_orientation_test SRCS sensor_orientation_test.cc DEPS aat_core)
aat_add_test(NAME core/parallel_test SRCS parallel_test.cc DEPS aat_core)
aat_add_test(NAME core/statistics_test SRCS statistics_test.cc DEPS aat_core)
