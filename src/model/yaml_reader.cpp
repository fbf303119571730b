#include "yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"

namespace tendril::model::yaml {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kUnitTolerance = 1e-6;      // |‖axis‖ - 1| accepted (then normalised)
constexpr double kRotationTolerance = 1e-6;  // |RᵀR - I| accepted for a given rotation matrix

}  // namespace

bool covers(const std::string& prefix, const std::string& path) {
  if (prefix.empty()) return true;
  if (path.rfind(prefix, 0) != 0) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

const std::string& source_of(const Context& c, const std::string& path) {
  const Origin* best = nullptr;
  for (const Origin& o : c.origins) {
    if (covers(o.path, path) && (best == nullptr || o.path.size() >= best->path.size())) best = &o;
  }
  return best != nullptr ? best->source : c.source;
}

YAML::Node parse(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": YAML error: " + std::string(e.what()));
  }
}

void fail(const Context& c, int line, const std::string& path, const std::string& rule) {
  for (auto it = c.overrides.rbegin(); it != c.overrides.rend(); ++it) {
    if (covers(it->first, path))
      throw InputError(c.source + ": --set " + it->second + ": " + path + ": " + rule);
  }
  throw InputError(source_of(c, path) + ":" + std::to_string(line) + ": " + path + ": " + rule);
}

void fail(const Context& c, const Field& f, const std::string& rule) {
  fail(c, f.line, f.path, rule);
}

int line_of(const YAML::Node& n, int fallback) {
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const int l = n.Mark().line;
  return l >= 0 ? l + 1 : fallback;
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return (n.Tag() == "!" ? "the string \"" : "'") + n.Scalar() + (n.Tag() == "!" ? "\"" : "'");
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// ---- MapReader ----

MapReader::MapReader(const Context& c, const Field& f, const std::vector<std::string>& allowed)
    : c_(c), f_(f) {
  if (!f.node.IsMap())
    fail(c, f, "must be a mapping of keys to values (got " + describe(f.node) + ")");
  for (auto it = f.node.begin(); it != f.node.end(); ++it) {
    const int key_line = line_of(it->first, f.line);
    if (!it->first.IsScalar()) fail(c, key_line, f.path, "keys must be plain names");
    const std::string key = it->first.Scalar();
    const std::string path = child_path(f.path, key);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::vector<std::string> sorted = allowed;
      std::sort(sorted.begin(), sorted.end());
      fail(c, key_line, path, "unknown key (allowed here: " + join(sorted) + ")");
    }
    if (fields_.count(key)) {
      fail(c, key_line, path,
           "duplicate key (first given at line " + std::to_string(fields_[key].line) + ")");
    }
    fields_[key] = Field{it->second, path, line_of(it->second, key_line)};
  }
}

std::optional<Field> MapReader::optional(const std::string& key) const {
  const auto it = fields_.find(key);
  if (it == fields_.end()) return std::nullopt;
  return it->second;
}

Field MapReader::required(const std::string& key, const std::string& hint) const {
  const auto it = fields_.find(key);
  if (it == fields_.end()) {
    fail(c_, f_.line, child_path(f_.path, key),
         "required field is missing" + (hint.empty() ? "" : " (" + hint + ")"));
  }
  return it->second;
}

void MapReader::forbid(const std::string& key, const std::string& rule) const {
  if (const auto f = optional(key)) fail(c_, *f, rule);
}

// ---- scalars ----

double read_number(const Context& c, const Field& f) {
  if (!f.node.IsScalar() || f.node.Tag() == "!")
    fail(c, f, "must be a number (got " + describe(f.node) + ")");
  double v = 0.0;
  try {
    v = f.node.as<double>();
  } catch (const YAML::Exception&) {
    fail(c, f, "must be a number (got " + describe(f.node) + ")");
  }
  if (!std::isfinite(v)) fail(c, f, "must be a finite number (got " + f.node.Scalar() + ")");
  return v;
}

double check_sign(const Context& c, const Field& f, double v, Sign sign) {
  if (sign == Sign::kPositive && !(v > 0.0))
    fail(c, f, "must be positive (got " + f.node.Scalar() + ")");
  if (sign == Sign::kNonNegative && !(v >= 0.0))
    fail(c, f, "must not be negative (got " + f.node.Scalar() + ")");
  return v;
}

double read_si(const Context& c, const Field& f, Sign sign) {
  return check_sign(c, f, read_number(c, f), sign);
}

double read_length(const Context& c, const Field& f, Sign sign) {
  return check_sign(c, f, read_number(c, f), sign) / c.length_divisor;
}

double read_angle(const Context& c, const Field& f, Sign sign) {
  const double v = check_sign(c, f, read_number(c, f), sign);
  return c.degrees ? v / 180.0 * kPi : v;
}

int read_integer(const Context& c, const Field& f) {
  const double v = read_number(c, f);
  if (v != std::floor(v)) fail(c, f, "must be an integer (got " + f.node.Scalar() + ")");
  if (std::abs(v) > 1e6) fail(c, f, "is out of range (got " + f.node.Scalar() + ")");
  return static_cast<int>(v);
}

bool read_bool(const Context& c, const Field& f) {
  if (!f.node.IsScalar() || f.node.Tag() == "!")
    fail(c, f, "must be true or false (got " + describe(f.node) + ")");
  try {
    return f.node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(c, f, "must be true or false (got " + describe(f.node) + ")");
  }
}

std::string read_string(const Context& c, const Field& f) {
  if (!f.node.IsScalar()) fail(c, f, "must be a text (got " + describe(f.node) + ")");
  return f.node.Scalar();
}

std::string read_choice(const Context& c, const Field& f, const std::string& what,
                        const std::vector<std::string>& allowed) {
  const std::string s = read_string(c, f);
  if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    fail(c, f, "unknown " + what + " '" + s + "' (allowed: " + join(allowed) + ")");
  }
  return s;
}

// ---- lists ----

std::vector<Field> read_list(const Context& c, const Field& f, const std::string& what,
                             std::size_t exact) {
  if (!f.node.IsSequence()) fail(c, f, "must be " + what + " (got " + describe(f.node) + ")");
  if (exact != 0 && f.node.size() != exact) {
    fail(c, f, "must be " + what + " (got " + std::to_string(f.node.size()) + " items)");
  }
  std::vector<Field> out;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    out.push_back(Field{f.node[i], index_path(f.path, i), line_of(f.node[i], f.line)});
  }
  return out;
}

Vec3 read_position(const Context& c, const Field& f) {
  const std::vector<Field> items = read_list(c, f, "a list of 3 lengths [x, y, z]", 3);
  return Vec3(read_length(c, items[0]), read_length(c, items[1]), read_length(c, items[2]));
}

Vec3 read_rpy(const Context& c, const Field& f) {
  const std::vector<Field> items = read_list(c, f, "a list of 3 angles [roll, pitch, yaw]", 3);
  return Vec3(read_angle(c, items[0]), read_angle(c, items[1]), read_angle(c, items[2]));
}

Mat3 rpy_matrix(const Vec3& rpy) {
  return math::rot_z(rpy[2]) * math::rot_y(rpy[1]) * math::rot_x(rpy[0]);
}

Vec3 read_unit_axis(const Context& c, const Field& f) {
  const std::vector<Field> items = read_list(c, f, "a list of 3 numbers [x, y, z]", 3);
  const Vec3 axis(read_number(c, items[0]), read_number(c, items[1]), read_number(c, items[2]));
  const double n = axis.norm();
  if (!(std::abs(n - 1.0) <= kUnitTolerance))
    fail(c, f, "must be a unit vector (got norm " + fmt(n) + ")");
  return axis / n;
}

Mat3 read_rotation_matrix(const Context& c, const Field& f) {
  const std::vector<Field> rows = read_list(c, f, "a 3 x 3 matrix given as 3 rows of 3 numbers", 3);
  Mat3 R;
  for (int i = 0; i < 3; ++i) {
    const std::vector<Field> row =
        read_list(c, rows[static_cast<std::size_t>(i)], "a row of 3 numbers", 3);
    for (int j = 0; j < 3; ++j) R(i, j) = read_number(c, row[static_cast<std::size_t>(j)]);
  }
  const double err = (R.transpose() * R - Mat3::Identity()).norm();
  if (!(err < kRotationTolerance)) {
    fail(c, f,
         "is not a rotation matrix (|R^T R - I| = " + fmt(err) + ", tolerance " +
             fmt(kRotationTolerance) + ")");
  }
  if (!(R.determinant() > 0.0))
    fail(c, f, "is not a rotation matrix (determinant " + fmt(R.determinant()) + ")");
  return R;
}

}  // namespace tendril::model::yaml
