// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/plausibility_output.h"

#include <ostream>
#include <stdexcept>

namespace aat {
namespace {

// YAML single-quoted scalar: a quote is doubled, nothing else is special.
std::string SingleQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    out += c == '\n' ? ' ' : c;
  }
  return out + "'";
}

}  // namespace

void LogPlausibility(const std::vector<PlausibilityWarning>& warnings,
                     std::ostream& log) {
  for (const PlausibilityWarning& w : warnings) {
    log << PlausibilitySeverityName(w.severity) << ": " << w.code << ": "
        << w.message << "\n";
  }
  log.flush();
}

std::string PlausibilityYaml(const std::vector<PlausibilityWarning>& warnings,
                             const std::string& strict_failure) {
  std::string y =
      "# plausibility of the adjustment (evaluation/plausibility.h)\n";
  if (!strict_failure.empty())
    y += "strict_failure: " + SingleQuoted(strict_failure) + "\n";
  if (warnings.empty()) return y + "warnings: []\n";
  y += "warnings:\n";
  for (const PlausibilityWarning& w : warnings) {
    y += "  - code: " + w.code + "\n";
    y += std::string("    severity: ") + PlausibilitySeverityName(w.severity) +
         "\n";
    y += "    message: " + SingleQuoted(w.message) + "\n";
    if (!w.items.empty()) {
      y += "    items: [";
      for (size_t i = 0; i < w.items.size(); ++i)
        y += (i ? ", " : "") + SingleQuoted(w.items[i]);
      y += "]\n";
    }
  }
  return y;
}

std::vector<PlausibilityWarning> PlausibilityFromYaml(const YAML::Node& node) {
  std::vector<PlausibilityWarning> warnings;
  if (!node || node.IsNull()) return warnings;
  for (const YAML::Node& entry : node) {
    PlausibilityWarning w;
    w.code = entry["code"].as<std::string>();
    w.message = entry["message"].as<std::string>();
    const std::optional<PlausibilitySeverity> severity =
        ParsePlausibilitySeverity(entry["severity"].as<std::string>());
    if (!severity) {
      throw std::runtime_error("warnings: severity must be note or warning");
    }
    w.severity = *severity;
    if (entry["items"]) w.items = entry["items"].as<std::vector<std::string>>();
    warnings.push_back(w);
  }
  return warnings;
}

void WritePlausibilityJsonObject(const PlausibilityWarning& w,
                                 JsonWriter* json,
                                 const std::string& label) {
  json->BeginObject();
  json->Key("code").Value(w.code);
  json->Key("severity").Value(PlausibilitySeverityName(w.severity));
  json->Key("message").Value(w.message);
  if (!label.empty()) json->Key("adjustment").Value(label);
  json->Key("items").BeginArray();
  for (const std::string& item : w.items) json->Value(item);
  json->EndArray();
  json->EndObject();
}

void WritePlausibilityJson(const std::vector<PlausibilityWarning>& warnings,
                           JsonWriter* json,
                           const std::string& label) {
  json->BeginArray();
  for (const PlausibilityWarning& w : warnings)
    WritePlausibilityJsonObject(w, json, label);
  json->EndArray();
}

}  // namespace aat
