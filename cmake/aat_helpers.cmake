# SPDX-License-Identifier: BSD-3-Clause
# Helpers that make every folder a static library and every *_test.cc a CTest test.

set(AAT_WARNING_FLAGS -Wall -Wextra)
if(AAT_WERROR)
  list(APPEND AAT_WARNING_FLAGS -Werror)
endif()

# aat_add_library(NAME aat_core SRCS a.h a.cc ... DEPS PUBLIC... )
function(aat_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${AAT_WARNING_FLAGS})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# aat_add_test(NAME core/rotation_test SRCS rotation_test.cc DEPS aat_core)
# Builds one binary per test file and registers it in CTest under NAME.
function(aat_add_test)
  if(NOT AAT_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SRCS;DEPS" ${ARGN})
  string(REPLACE "/" "_" target ${ARG_NAME})
  add_executable(${target} ${ARG_SRCS})
  target_compile_options(${target} PRIVATE ${AAT_WARNING_FLAGS})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} aat_testing)
  add_test(NAME ${ARG_NAME} COMMAND ${target}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  # The sanitizers make the code about ten times slower (issue 14: e.g.
  # brighton_beach_test 43 s -> 477 s): the limits grow with it.
  if(AAT_SANITIZE)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 10")
  endif()
  # ctest -L unit / -L integration (the `aat` CLI end to end).
  if(ARG_NAME MATCHES "^integration/")
    set(label integration)
  else()
    set(label unit)
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    LABELS ${label}
    ENVIRONMENT "AAT_SOURCE_DIR=${PROJECT_SOURCE_DIR};AAT_BINARY_DIR=${PROJECT_BINARY_DIR};AAT_EXE=$<TARGET_FILE:aat>")
endfunction()
