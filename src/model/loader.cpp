#include "tendril/model/loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "yaml_reader.hpp"

namespace tendril::model {

namespace detail {
// Defined in the builtin_robots.cpp that src/model/CMakeLists.txt generates from robots/*.yaml.
extern const char* const kBuiltinRobotNames[];
extern const char* const kBuiltinRobotYaml[];
extern const int kNumBuiltinRobots;
}  // namespace detail

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSameAngleTolerance = 1e-9;  // [rad]
constexpr double kOppositeTolerance = 1e-6;   // [rad], as Robot checks

using yaml::check_sign;
using yaml::Context;
using yaml::describe;
using yaml::fail;
using yaml::Field;
using yaml::fmt;
using yaml::index_path;
using yaml::join;
using yaml::line_of;
using yaml::MapReader;
using yaml::read_angle;
using yaml::read_bool;
using yaml::read_integer;
using yaml::read_length;
using yaml::read_list;
using yaml::read_number;
using yaml::read_position;
using yaml::read_si;
using yaml::read_string;
using yaml::Sign;

/// An area in the file's unit squared, returned in m^2.
double read_area(const Context& c, const Field& f) {
  return check_sign(c, f, read_number(c, f), Sign::kPositive) /
         (c.length_divisor * c.length_divisor);
}

/// Names end up in coordinate names ("seg1.theta") and interface names ("seg1.b1/position").
std::string read_name(const Context& c, const Field& f) {
  const std::string s = read_string(c, f);
  const auto ok_char = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '_' || ch == '-';
  };
  const bool ok = !s.empty() && !(s[0] >= '0' && s[0] <= '9') && s[0] != '-' &&
                  std::all_of(s.begin(), s.end(), ok_char);
  if (!ok) {
    fail(c, f,
         "must be a name of letters, digits, '_' and '-' that starts with a letter or '_' (got '" +
             s + "')");
  }
  return s;
}

// ---- lists ----

/// [min, max] with min < max; `read` converts one item.
template <typename Read>
std::pair<double, double> read_limits(const Context& c, const Field& f, Read read) {
  const std::vector<Field> items = read_list(c, f, "a list [min, max]", 2);
  const double lo = read(items[0]);
  const double hi = read(items[1]);
  if (!(lo < hi)) {
    fail(c, f,
         "min must be below max (got [" + items[0].node.Scalar() + ", " + items[1].node.Scalar() +
             "])");
  }
  return {lo, hi};
}

std::pair<double, double> read_length_limits(const Context& c, const Field& f) {
  return read_limits(c, f, [&](const Field& x) { return read_length(c, x); });
}

std::pair<double, double> read_angle_limits(const Context& c, const Field& f) {
  return read_limits(c, f, [&](const Field& x) { return read_angle(c, x); });
}

// ---- poses ----

/// position + (rpy | rotation). rpy = [roll, pitch, yaw]: R = Rot(yaw, z) Rot(pitch, y) Rot(roll,
/// x).
Pose read_pose_fields(const Context& c, const MapReader& m) {
  Pose X;
  if (const auto p = m.optional("position")) X.p = read_position(c, *p);
  const auto rpy = m.optional("rpy");
  const auto rot = m.optional("rotation");
  if (rpy && rot) fail(c, *rot, "give either rpy or rotation, not both");
  if (rpy) X.R = yaml::rpy_matrix(yaml::read_rpy(c, *rpy));
  if (rot) X.R = math::orthonormalize(yaml::read_rotation_matrix(c, *rot));
  return X;
}

// ---- stages ----

Tube read_tube(const Context& c, const Field& f) {
  const MapReader m(c, f, {"od", "id", "E", "G"});
  Tube t;
  const Field od = m.required("od");
  t.od = read_length(c, od, Sign::kPositive);
  if (const auto id = m.optional("id")) {
    t.id = read_length(c, *id, Sign::kNonNegative);
    if (!(t.id < t.od)) {
      fail(c, *id,
           "inner diameter must be below the outer diameter (got id " + id->node.Scalar() +
               ", od " + od.node.Scalar() + ")");
    }
  }
  if (const auto E = m.optional("E")) t.E = read_si(c, *E, Sign::kPositive);
  if (const auto G = m.optional("G")) t.G = read_si(c, *G, Sign::kPositive);
  return t;
}

ActuationLine read_line(const Context& c, const Field& f) {
  const MapReader m(c, f,
                    {"length", "E", "od", "id", "area", "mu", "wrap_angle", "backlash", "preload"});
  ActuationLine l;
  if (const auto x = m.optional("length")) l.length = read_length(c, *x, Sign::kPositive);
  if (const auto x = m.optional("E")) l.E = read_si(c, *x, Sign::kPositive);
  const auto area = m.optional("area");
  const auto od = m.optional("od");
  const auto id = m.optional("id");
  if (area && (od || id)) fail(c, *area, "give either area or od/id, not both");
  if (area) l.area = read_area(c, *area);
  if (id && !od) fail(c, *id, "needs od as well");
  if (od) {
    Tube t;
    t.od = read_length(c, *od, Sign::kPositive);
    if (id) {
      t.id = read_length(c, *id, Sign::kNonNegative);
      if (!(t.id < t.od)) {
        fail(c, *id,
             "inner diameter must be below the outer diameter (got id " + id->node.Scalar() +
                 ", od " + od->node.Scalar() + ")");
      }
    }
    l.area = t.area();
  }
  if (const auto x = m.optional("mu")) l.mu = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("wrap_angle")) l.wrap_angle = read_angle(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("backlash")) l.backlash = read_length(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("preload")) l.preload = read_si(c, *x, Sign::kNonNegative);
  return l;
}

double angle_gap(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

void read_segment(const Context& c, const MapReader& m, Stage& st) {
  SegmentParams& s = st.segment;
  s.length = read_length(c, m.required("length"), Sign::kPositive);
  const Field disks = m.required("disks");
  s.disks = read_integer(c, disks);
  if (s.disks < 2)
    fail(c, disks,
         "must be at least 2: the base disk and the end disk (got " + disks.node.Scalar() + ")");
  if (const auto t = m.optional("disk_thickness")) {
    s.disk_thickness = read_length(c, *t, Sign::kNonNegative);
    if (!(s.disks * s.disk_thickness < s.length)) {
      fail(c, *t,
           "the disks (" + std::to_string(s.disks) + " x " + t->node.Scalar() +
               ") must be shorter than the segment length");
    }
  }
  if (const auto p = m.optional("passive")) s.passive = read_bool(c, *p);
  if (const auto lim = m.optional("theta_limits"))
    std::tie(s.theta_min, s.theta_max) = read_angle_limits(c, *lim);
  s.primary = read_tube(c, m.required("primary"));
  if (const auto r = m.optional("pitch_radius"))
    s.pitch_radius = read_length(c, *r, Sign::kPositive);

  if (s.passive) {
    const std::string rule = "a passive segment has no backbones or actuators of its own";
    for (const char* key :
         {"backbones", "backbone_offset", "backbone_angles", "secondary", "actuators", "line"}) {
      m.forbid(key, rule);
    }
    return;
  }

  const Field radius = m.required("pitch_radius");
  const auto count = m.optional("backbones");
  const auto angles = m.optional("backbone_angles");
  if (count && angles)
    fail(c, *angles, "give either backbones (a count) or backbone_angles, not both");
  if (!count && !angles) m.required("backbones", "or give backbone_angles");
  if (angles) {
    m.forbid("backbone_offset",
             "applies only with backbones (a count); give the angles themselves instead");
    const std::vector<Field> items = read_list(c, *angles, "a list of angles");
    for (const Field& a : items) s.backbone_angles.push_back(read_angle(c, a));
    if (s.backbone_angles.size() < 3) {
      fail(c, *angles,
           "an active segment needs at least 3 secondary backbones (got " +
               std::to_string(s.backbone_angles.size()) + ")");
    }
    for (size_t i = 0; i < items.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (angle_gap(s.backbone_angles[i], s.backbone_angles[j]) < kSameAngleTolerance) {
          fail(c, items[i],
               "backbones " + std::to_string(j + 1) + " and " + std::to_string(i + 1) +
                   " are at the same angle");
        }
      }
    }
  } else {
    const int n = read_integer(c, *count);
    if (n < 3)
      fail(
          c, *count,
          "an active segment needs at least 3 secondary backbones (got " + std::to_string(n) + ")");
    if (n > 64) fail(c, *count, "at most 64 secondary backbones (got " + std::to_string(n) + ")");
    double offset = 0.0;
    if (const auto o = m.optional("backbone_offset")) offset = read_angle(c, *o);
    for (int i = 0; i < n; ++i) s.backbone_angles.push_back(offset + 2.0 * kPi * i / n);
  }
  const int nb = static_cast<int>(s.backbone_angles.size());
  s.secondary = read_tube(c, m.required("secondary"));
  const double clearance = 0.5 * (s.primary.od + s.secondary.od);
  if (!(s.pitch_radius > clearance)) {
    fail(c, radius,
         "must exceed (primary.od + secondary.od) / 2 = " + fmt(clearance * c.length_divisor) +
             " so the secondary backbones clear the primary backbone (got " + radius.node.Scalar() +
             ")");
  }

  if (const auto acts = m.optional("actuators")) {
    const std::vector<Field> groups =
        read_list(c, *acts, "a list of backbone groups, e.g. [[1, 3], [2, 4]]");
    std::vector<int> owner(static_cast<size_t>(nb), -1);
    for (size_t g = 0; g < groups.size(); ++g) {
      const std::vector<Field> items =
          read_list(c, groups[g], "a list of 1-based backbone numbers, e.g. [1, 3]");
      if (items.empty()) fail(c, groups[g], "an actuator needs at least one backbone");
      std::vector<int> group;
      for (const Field& item : items) {
        const int b = read_integer(c, item);
        if (b < 1 || b > nb) {
          fail(c, item,
               "backbone " + std::to_string(b) +
                   " does not exist (the segment has backbones 1 to " + std::to_string(nb) + ")");
        }
        int& o = owner[static_cast<size_t>(b - 1)];
        if (o >= 0) {
          fail(c, item,
               "backbone " + std::to_string(b) + " is driven twice (it is already in " +
                   index_path(acts->path, static_cast<size_t>(o)) + ")");
        }
        o = static_cast<int>(g);
        if (!group.empty()) {
          const double phi0 = s.backbone_angles[static_cast<size_t>(group.front())];
          const double phi = s.backbone_angles[static_cast<size_t>(b - 1)];
          if (std::abs(angle_gap(phi, phi0) - kPi) > kOppositeTolerance) {
            fail(c, item,
                 "backbone " + std::to_string(b) + " is not diametrically opposite backbone " +
                     std::to_string(group.front() + 1) + " (" +
                     fmt(angle_gap(phi, phi0) * 180.0 / kPi) +
                     " deg apart): only opposite backbones can share an actuator");
          }
        }
        group.push_back(b - 1);
      }
      s.actuators.push_back(group);
    }
    for (int b = 0; b < nb; ++b) {
      if (owner[static_cast<size_t>(b)] < 0)
        fail(c, *acts, "backbone " + std::to_string(b + 1) + " has no actuator");
    }
  }
  if (const auto l = m.optional("line")) s.line = read_line(c, *l);
}

void read_insertion(const Context& c, const MapReader& m, Stage& st) {
  InsertionParams& p = st.insertion;
  if (const auto a = m.optional("axis")) p.axis = yaml::read_unit_axis(c, *a);
  std::tie(p.min, p.max) = read_length_limits(c, m.required("limits"));
}

void read_planar(const Context& c, const MapReader& m, Stage& st) {
  PlanarParams& p = st.planar;
  std::tie(p.x_min, p.x_max) = read_length_limits(c, m.required("x_limits"));
  std::tie(p.z_min, p.z_max) = read_length_limits(c, m.required("z_limits"));
}

void read_wrist(const Context& c, const MapReader& m, Stage& st) {
  WristRollParams& w = st.wrist;
  w.radius = read_length(c, m.required("radius"), Sign::kPositive);
  if (const auto lim = m.optional("limits"))
    std::tie(w.gamma_min, w.gamma_max) = read_angle_limits(c, *lim);
  if (const auto r = m.optional("line_radius"))
    w.line_radius = read_length(c, *r, Sign::kNonNegative);
  if (const auto a = m.optional("line_angle")) w.line_angle = read_angle(c, *a);
}

const std::vector<std::pair<StageType, std::vector<std::string>>>& stage_keys() {
  static const std::vector<std::pair<StageType, std::vector<std::string>>> keys = {
      {StageType::kSegment,
       {"type", "name", "length", "pitch_radius", "backbones", "backbone_offset", "backbone_angles",
        "disks", "disk_thickness", "passive", "theta_limits", "primary", "secondary", "actuators",
        "line"}},
      {StageType::kInsertion, {"type", "name", "axis", "limits"}},
      {StageType::kPlanar, {"type", "name", "x_limits", "z_limits"}},
      {StageType::kWristRoll, {"type", "name", "radius", "limits", "line_radius", "line_angle"}},
      {StageType::kToolOffset, {"type", "name", "position", "rpy", "rotation"}},
  };
  return keys;
}

Stage read_stage(const Context& c, const Field& f) {
  if (!f.node.IsMap())
    fail(c, f, "must be a mapping with a type and a name (got " + describe(f.node) + ")");
  const YAML::Node& map = f.node;  // const access: looking a key up must not insert it
  const YAML::Node type_node = map["type"];
  if (!type_node.IsDefined()) fail(c, f.line, f.path + ".type", "required field is missing");
  const Field type_field{type_node, f.path + ".type", line_of(type_node, f.line)};
  const std::string type = read_string(c, type_field);
  Stage st;
  const std::vector<std::string>* allowed = nullptr;
  std::vector<std::string> type_names;
  for (const auto& [t, keys] : stage_keys()) {
    type_names.push_back(stage_type_name(t));
    if (type == stage_type_name(t)) {
      st.type = t;
      allowed = &keys;
    }
  }
  if (!allowed)
    fail(c, type_field, "unknown stage type '" + type + "' (allowed: " + join(type_names) + ")");
  const MapReader m(c, f, *allowed);
  st.name = read_name(c, m.required("name"));
  switch (st.type) {
    case StageType::kSegment:
      read_segment(c, m, st);
      break;
    case StageType::kInsertion:
      read_insertion(c, m, st);
      break;
    case StageType::kPlanar:
      read_planar(c, m, st);
      break;
    case StageType::kWristRoll:
      read_wrist(c, m, st);
      break;
    case StageType::kToolOffset:
      st.tool.X = read_pose_fields(c, m);
      break;
  }
  return st;
}

/// Robot's own checks name "stages[i]..." without a line; add the stage's line.
[[noreturn]] void rethrow_with_line(const Context& c, const InputError& e,
                                    const std::vector<int>& stage_lines) {
  std::string msg = e.what();
  const std::string prefix = c.source + ": ";
  if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
  int line = 1;
  if (msg.rfind("stages[", 0) == 0) {
    const size_t i = static_cast<size_t>(std::atoi(msg.c_str() + 7));
    if (i < stage_lines.size()) line = stage_lines[i];
  }
  throw InputError(c.source + ":" + std::to_string(line) + ": " + msg);
}

const std::map<std::string, std::string>& builtin_table() {
  static const std::map<std::string, std::string> table = [] {
    std::map<std::string, std::string> t;
    for (int i = 0; i < detail::kNumBuiltinRobots; ++i)
      t[detail::kBuiltinRobotNames[i]] = detail::kBuiltinRobotYaml[i];
    return t;
  }();
  return table;
}

}  // namespace

Robot load_robot_yaml(const std::string& yaml_text, const std::string& source) {
  Context c;
  c.source = source;
  YAML::Node root = yaml::parse(yaml_text, source);
  if (!root.IsDefined() || root.IsNull()) {
    throw InputError(source +
                     ":1: empty robot description (expected a mapping with name and stages)");
  }
  if (!root.IsMap()) {
    throw InputError(source + ":" + std::to_string(line_of(root, 1)) +
                     ": the robot description must be a mapping with name and stages (got " +
                     describe(root) + ")");
  }
  const MapReader top(c, Field{root, "", line_of(root, 1)},
                      {"name", "summary", "units", "angles", "base", "stages"});
  if (const auto u = top.optional("units")) {
    const std::string unit = read_string(c, *u);
    if (unit == "mm") {
      c.length_divisor = 1000.0;
    } else if (unit != "m") {
      fail(c, *u, "must be m or mm (got '" + unit + "')");
    }
  }
  if (const auto a = top.optional("angles")) {
    const std::string unit = read_string(c, *a);
    if (unit == "deg") {
      c.degrees = true;
    } else if (unit != "rad") {
      fail(c, *a, "must be rad or deg (got '" + unit + "')");
    }
  }

  RobotDescription d;
  d.source = source;
  d.name = read_name(c, top.required("name"));
  if (const auto s = top.optional("summary")) d.summary = read_string(c, *s);
  if (const auto b = top.optional("base"))
    d.X_WB = read_pose_fields(c, MapReader(c, *b, {"position", "rpy", "rotation"}));

  const Field stages = top.required("stages");
  const std::vector<Field> items = read_list(c, stages, "a list of stages");
  if (items.empty()) fail(c, stages, "a robot needs at least one stage");
  std::vector<int> stage_lines;
  std::map<std::string, size_t> first_use;
  int rotating_stage = -1;  // a wrist roll or tool offset: no continuum segment may follow it
  for (size_t i = 0; i < items.size(); ++i) {
    Stage st = read_stage(c, items[i]);
    const YAML::Node& item = items[i].node;  // const access: lookups do not insert
    const YAML::Node name_node = item["name"];
    const auto [it, fresh] = first_use.emplace(st.name, i);
    if (!fresh) {
      fail(c, line_of(name_node, items[i].line), items[i].path + ".name",
           "duplicate stage name '" + st.name + "' (already the name of stages[" +
               std::to_string(it->second) + "])");
    }
    if (st.type == StageType::kSegment && rotating_stage >= 0) {
      fail(c, line_of(item["type"], items[i].line), items[i].path + ".type",
           "a continuum segment cannot follow a wrist roll or tool offset (stages[" +
               std::to_string(rotating_stage) + "])");
    }
    if (st.type == StageType::kWristRoll || st.type == StageType::kToolOffset) {
      if (rotating_stage < 0) rotating_stage = static_cast<int>(i);
    }
    stage_lines.push_back(items[i].line);
    d.stages.push_back(std::move(st));
  }
  try {
    return Robot(std::move(d));
  } catch (const InputError& e) { rethrow_with_line(c, e, stage_lines); }
}

Robot load_robot_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path + ": cannot read the robot description file (" + std::strerror(errno) +
                     ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the robot description file (read error)");
  return load_robot_yaml(text.str(), path);
}

std::vector<std::string> builtin_robot_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : builtin_table()) names.push_back(name);
  return names;  // std::map keeps them sorted
}

const std::string& builtin_robot_yaml(const std::string& name) {
  const auto& table = builtin_table();
  const auto it = table.find(name);
  if (it == table.end()) {
    throw InputError("unknown built-in robot '" + name +
                     "' (known: " + join(builtin_robot_names()) + ")");
  }
  return it->second;
}

Robot builtin_robot(const std::string& name) {
  return load_robot_yaml(builtin_robot_yaml(name), "preset:" + name);
}

Robot resolve_robot(const std::string& name_or_path) {
  if (builtin_table().count(name_or_path)) return builtin_robot(name_or_path);
  std::ifstream probe(name_or_path);
  if (!probe) {
    throw InputError("robot '" + name_or_path + "' is neither a built-in robot (" +
                     join(builtin_robot_names()) + ") nor a readable file (" +
                     std::strerror(errno) + ")");
  }
  return load_robot_file(name_or_path);
}

}  // namespace tendril::model
