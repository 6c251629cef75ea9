# SPDX-License-Identifier: BSD-3-Clause
# aat_testing is defined in the top-level CMakeLists (before the modules) so
# that every module's tests can link it.
