#pragma once
// Helpers shared by the `tendril` subcommands: argument parsing with clear errors, robot
// arguments, JSON conversion of poses and matrices, and aligned human-readable tables.

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "tendril/app/runner.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::cli {

using Json = nlohmann::ordered_json;

/// Bad input on the command line: `what` is the rule broken, `where` the flag or argument at
/// fault ("--psi", "ROBOT argument 'foo'"). Printed as `tendril: error: <what> (<where>)`.
class ArgError : public InputError {
 public:
  ArgError(const std::string& where, const std::string& what) : InputError(what), where_(where) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

/// The error line for an exception: "<what> (<where>)" without the "tendril: error: " prefix.
/// ArgError carries its place; an InputError whose message starts with "<file>:<line>: "
/// (the loaders' form) is split there; otherwise `fallback_where` (the command) is used.
std::string error_line(const std::exception& e, const std::string& fallback_where);

// ---- Parsing --------------------------------------------------------------------------

/// Parses one finite number; throws ArgError(flag) naming the text otherwise.
double parse_number(const std::string& text, const std::string& flag);

/// Parses a comma-separated list "v1,v2,..." of finite numbers. Throws ArgError(flag) naming
/// the first bad element by position and text (empty, not a number, NaN or infinite).
std::vector<double> parse_list(const std::string& text, const std::string& flag);

/// As parse_list, and requires exactly `expected` values; `what` names them in the error
/// ("configuration coordinates").
VecX parse_vector(const std::string& text, const std::string& flag, int expected,
                  const std::string& what);

/// Whether Psi coordinate i of the robot is an angle (segment theta and delta, wrist gamma);
/// the others are lengths (insertion, planar stage).
bool is_angular_psi(const model::Robot& robot, int i);

/// Parses Psi (n values, one per robot.psi_names()) from `text`. With `deg`, the angular
/// coordinates are given in degrees and converted to radians; lengths stay metres. Every value
/// must lie within the robot's limits (robot.psi_min(), psi_max()).
VecX parse_psi(const model::Robot& robot, const std::string& text, bool deg,
               const std::string& flag = "--psi");

/// A ROBOT argument: a built-in preset name or a description file. Errors that do not name a
/// file location are reported against the argument.
model::Robot load_robot_arg(const std::string& name_or_path);

// ---- JSON -------------------------------------------------------------------------------

/// A number, or null when it is not finite.
Json number_json(double v);

/// A vector as a JSON array.
Json vector_json(const Eigen::Ref<const VecX>& v);

/// A matrix as an array of rows.
Json matrix_json(const Eigen::Ref<const MatX>& m);

/// A pose as {"p": [x, y, z], "R": [[...], [...], [...]]}.
Json pose_json(const Pose& X);

/// Prints JSON on one line followed by a newline. Doubles are printed with the shortest
/// representation that reads back to the same double (at most 17 significant digits).
void print_json(std::ostream& out, const Json& j);

// ---- Human output ---------------------------------------------------------------------

/// A number for tables: `digits` significant digits, "nan"/"inf" spelled out.
std::string format_number(double v, int digits = 6);

/// An aligned text table. Columns whose cells all look numeric are right-aligned.
class Table {
 public:
  explicit Table(std::vector<std::string> header);
  void add_row(std::vector<std::string> cells);
  void print(std::ostream& out, const std::string& indent = "") const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// Prints the metrics (name, value) and, if any, the checks (name, ok, value, limit) of a run
/// or an experiment as two tables separated by a blank line.
void print_metrics_and_checks(std::ostream& out, const std::map<std::string, double>& metrics,
                              const std::vector<app::CheckResult>& checks);

/// Prints a matrix as a table with row and column labels (labels may be empty: indices).
void print_matrix(std::ostream& out, const Eigen::Ref<const MatX>& m,
                  const std::vector<std::string>& row_names,
                  const std::vector<std::string>& col_names, const std::string& indent = "  ");

}  // namespace tendril::cli
