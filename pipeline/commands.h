// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Subcommands of the `aat` executable. Each Add*Command registers one
// subcommand with its flags on `app`; flags are turned into Options there and
// nowhere else (STYLE.md). A subcommand's callback throws on failure; main
// prints the one-line error and exits non-zero.

#include <CLI/CLI.hpp>

namespace aat {

void AddGeorefCommand(CLI::App* app);
void AddEvaluateCommand(CLI::App* app);
void AddAdjustCommand(CLI::App* app);
void AddSimulateCommand(CLI::App* app);
void AddExtractCommand(CLI::App* app);
void AddPairsCommand(CLI::App* app);
void AddMatchCommand(CLI::App* app);
void AddTracksCommand(CLI::App* app);
void AddRunCommand(CLI::App* app);

}  // namespace aat
