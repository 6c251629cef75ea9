# SPDX-License-Identifier: BSD-3-Clause
# Block simulator with ground truth (aat simulate) and the image renderer.
