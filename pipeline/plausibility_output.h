// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Plausibility warnings (evaluation/plausibility.h) in the outputs of `aat
// adjust`, `aat run` and `aat evaluate`:
//   log            one line per finding, "warning: <code>: <message>" (a
//                  note: "note: <code>: <message>")
//   summary.yaml   `warnings:` a list of {code, severity, message}
//   adjustment.json, report.json
//                  `plausibility_warnings`: [{code, severity, message,
//                  items}] (report.json adds the adjustment's label)

#include "evaluation/plausibility.h"
#include "io/json_writer.h"

#include <yaml-cpp/yaml.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace aat {

// Writes each finding as one line to `log`.
void LogPlausibility(const std::vector<PlausibilityWarning>& warnings,
                     std::ostream& log);

// The `warnings:` block of summary.yaml (with a comment line; "warnings: []"
// when there are none), newline-terminated, strings single-quoted; with a
// `strict_failure` (StrictPlausibilityFailure under --strict) also
// "strict_failure: '<message>'".
std::string PlausibilityYaml(const std::vector<PlausibilityWarning>& warnings,
                             const std::string& strict_failure = "");

// Inverse of PlausibilityYaml: the list under `node` (a missing or null node
// is no warnings). Throws (YAML::Exception, std::runtime_error) on a
// malformed entry.
std::vector<PlausibilityWarning> PlausibilityFromYaml(const YAML::Node& node);

// One finding as a JSON object {code, severity, message[, adjustment],
// items}; `label`, when not empty, is written as "adjustment".
void WritePlausibilityJsonObject(const PlausibilityWarning& warning,
                                 JsonWriter* json,
                                 const std::string& label = "");
// A JSON array of such objects.
void WritePlausibilityJson(const std::vector<PlausibilityWarning>& warnings,
                           JsonWriter* json,
                           const std::string& label = "");

}  // namespace aat
