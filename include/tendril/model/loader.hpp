#pragma once
// Loading robot descriptions: YAML files, built-in presets (the files of robots/ compiled in).
// Format: docs/robots.md.

#include <string>
#include <vector>

#include "tendril/model/robot.hpp"

namespace tendril::model {

/// Parses a YAML robot description. `source` names it in error messages (a path or
/// "preset:<name>"). Throws InputError "<source>:<line>: <field>: <rule broken>".
Robot load_robot_yaml(const std::string& yaml_text, const std::string& source);

/// Reads and parses a description file. Throws InputError if unreadable or invalid.
Robot load_robot_file(const std::string& path);

/// Names of the built-in presets, sorted.
std::vector<std::string> builtin_robot_names();

/// The YAML text of a built-in preset; throws InputError naming the known presets if none.
const std::string& builtin_robot_yaml(const std::string& name);

/// A built-in preset by name.
Robot builtin_robot(const std::string& name);

/// A ROBOT argument: a preset name, else a path to a description file.
Robot resolve_robot(const std::string& name_or_path);

}  // namespace tendril::model
