#pragma once
// Reading a validated YAML description: the robot files (loader.cpp) and the scenario files
// (src/app/scenario.cpp) share these readers, so both report a bad field the same way:
//   <source>:<line>: <field path>: <rule>
// or, for a field set on the command line, <source>: --set <argument>: <field path>: <rule>.
// Private to the library: no installed header includes yaml-cpp.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::model::yaml {

/// Where the fields at and below `path` were written, in a tree merged from several files (a
/// scenario's extends): "" is the whole tree.
struct Origin {
  std::string path;
  std::string source;
};

/// What applies to the whole file: where it came from, its units and the overrides applied.
struct Context {
  std::string source;
  double length_divisor = 1.0;  // file length unit -> m: divide (exact for mm: correctly rounded)
  bool degrees = false;
  /// (field path set, the --set argument): an error below such a path names the argument.
  std::vector<std::pair<std::string, std::string>> overrides;
  /// The files of a merged tree: the longest path that covers a field names its file (the
  /// later of two equal ones); a field none covers is `source`'s.
  std::vector<Origin> origins;
};

/// True when `path` is `prefix` or lies below it ("a" covers "a.b" and "a[0]", "" everything).
bool covers(const std::string& prefix, const std::string& path);
/// The file the field at `path` was written in (Context::origins, else Context::source).
const std::string& source_of(const Context& c, const std::string& path);

/// A YAML node with the path of the field it holds and the 1-based line to report.
struct Field {
  YAML::Node node;
  std::string path;
  int line = 1;
};

/// The YAML text parsed; a syntax error is an InputError naming `source` and the line.
YAML::Node parse(const std::string& text, const std::string& source);

[[noreturn]] void fail(const Context& c, int line, const std::string& path,
                       const std::string& rule);
[[noreturn]] void fail(const Context& c, const Field& f, const std::string& rule);

/// 1-based line of a node; null nodes have no reliable mark, so the caller's line is used.
int line_of(const YAML::Node& n, int fallback);
/// How a node reads in an error message: 'x', the string "x", a list, a mapping, nothing.
std::string describe(const YAML::Node& n);
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");
std::string child_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& path, std::size_t i);
/// A number with 6 significant digits, for messages.
std::string fmt(double v);

/// The keys of a mapping, checked against the allowed ones (unknown and duplicate keys fail).
class MapReader {
 public:
  MapReader(const Context& c, const Field& f, const std::vector<std::string>& allowed);

  bool has(const std::string& key) const { return fields_.count(key) != 0; }
  std::optional<Field> optional(const std::string& key) const;
  Field required(const std::string& key, const std::string& hint = "") const;
  /// Fails if the key is present: it does not apply here (`rule` says why).
  void forbid(const std::string& key, const std::string& rule) const;
  const Field& field() const { return f_; }

 private:
  const Context& c_;
  Field f_;
  std::map<std::string, Field> fields_;
};

// ---- scalars ----

enum class Sign { kAny, kPositive, kNonNegative };

/// A finite number.
double read_number(const Context& c, const Field& f);
double check_sign(const Context& c, const Field& f, double v, Sign sign);
/// A quantity that is the same in every file (s, Hz, N, Pa, gains, friction coefficients).
double read_si(const Context& c, const Field& f, Sign sign = Sign::kAny);
/// A length (or a length per second, ...) in the file's unit, returned in m. Division by 1000 is
/// correctly rounded: "1.5" mm gives exactly the double nearest 0.0015.
double read_length(const Context& c, const Field& f, Sign sign = Sign::kAny);
/// An angle (or an angular rate) in the file's unit, returned in rad; x / 180 * pi is exact for
/// multiples of 90 deg.
double read_angle(const Context& c, const Field& f, Sign sign = Sign::kAny);
/// An integer of at most 1e6 in magnitude.
int read_integer(const Context& c, const Field& f);
bool read_bool(const Context& c, const Field& f);
std::string read_string(const Context& c, const Field& f);
/// One of `allowed`; `what` names the kind of value in the message ("controller type").
std::string read_choice(const Context& c, const Field& f, const std::string& what,
                        const std::vector<std::string>& allowed);

// ---- lists ----

/// The items of a list (`what` describes it in the message); `exact` > 0 requires that length.
std::vector<Field> read_list(const Context& c, const Field& f, const std::string& what,
                             std::size_t exact = 0);
/// [x, y, z] lengths.
Vec3 read_position(const Context& c, const Field& f);
/// [roll, pitch, yaw] angles.
Vec3 read_rpy(const Context& c, const Field& f);
/// R = Rot(yaw, z) Rot(pitch, y) Rot(roll, x).
Mat3 rpy_matrix(const Vec3& rpy);
/// A unit direction [x, y, z] (normalised when within 1e-6 of unit length).
Vec3 read_unit_axis(const Context& c, const Field& f);
/// A 3 x 3 rotation given as 3 rows (|RᵀR − I| < 1e-6, det > 0; returned as given).
Mat3 read_rotation_matrix(const Context& c, const Field& f);

}  // namespace tendril::model::yaml
