#pragma once
// Helpers shared by the runner and the experiments (not installed).

#include <filesystem>
#include <string>

#include "tendril/app/report.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::app::detail {

/// The shortest decimal text that reads back as exactly v ("nan" for a non-finite v).
std::string shortest(double v);

/// UTC time stamp for default folder names: YYYYmmdd-HHMMSS.
std::string timestamp();

/// Writes text to p; throws std::runtime_error naming p when the file system refuses.
void write_text(const std::filesystem::path& p, const std::string& text);

/// Whether a configuration coordinate name is an angle (ends in .theta, .delta or .gamma).
bool is_angle_coordinate(const std::string& name);

/// A segment stage drawn in the report's replay: its name, a tube of its backbones' pitch
/// circle (a passive segment: of its backbone), no disks.
ReportLink segment_link(const model::Stage& stage);

/// Whether `value op limit` holds (op: <= >= < > ==); a non-finite value never passes.
bool check_passes(const std::string& op, double value, double limit);

}  // namespace tendril::app::detail
