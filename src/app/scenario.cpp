#include "tendril/app/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app_util.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/model/robot.hpp"
#include "yaml_reader.hpp"

namespace tendril::app {

namespace detail {
// Defined in the builtin_scenarios.cpp that src/app/CMakeLists.txt generates from scenarios/*.yaml.
extern const char* const kBuiltinScenarioNames[];
extern const char* const kBuiltinScenarioYaml[];
extern const int kNumBuiltinScenarios;
// Master motions of the built-in scenarios (scenarios/data/*.csv), in builtin_master_data.cpp.
extern const char* const kBuiltinMasterDataNames[];
extern const char* const kBuiltinMasterDataYaml[];
extern const int kNumBuiltinMasterDatas;
}  // namespace detail

namespace {

namespace fs = std::filesystem;

/// What applies to the whole file: its source, units and overrides, and the folder that relative
/// paths in it start from.
struct Context : model::yaml::Context {
  std::string base_dir;
};

using model::yaml::check_sign;
using model::yaml::child_path;
using model::yaml::describe;
using model::yaml::fail;
using model::yaml::Field;
using model::yaml::fmt;
using model::yaml::index_path;
using model::yaml::join;
using model::yaml::line_of;
using model::yaml::MapReader;
using model::yaml::read_angle;
using model::yaml::read_bool;
using model::yaml::read_choice;
using model::yaml::read_length;
using model::yaml::read_list;
using model::yaml::read_number;
using model::yaml::read_position;
using model::yaml::read_rotation_matrix;
using model::yaml::read_rpy;
using model::yaml::read_si;
using model::yaml::read_string;
using model::yaml::read_unit_axis;
using model::yaml::rpy_matrix;
using model::yaml::Sign;

constexpr double kRateTolerance = 1e-9;  // relative: joint / rate must be this close to an integer
constexpr double kQuaternionTolerance =
    1e-3;  // |‖q‖ - 1| accepted in a master CSV (then normalised)

// ---- the schema: allowed keys of every mapping, by schema path ("a.b", lists as "a[]") ----

const std::map<std::string, std::vector<std::string>>& schema_maps() {
  static const std::map<std::string, std::vector<std::string>> maps = {
      {"",
       {"name", "description", "extends", "robot", "duration", "seed", "units", "angles", "rates",
        "environment", "plant", "controller", "trajectory", "master", "sensing", "metrics",
        "checks"}},
      {"rates", {"joint", "config", "tracker", "force", "master", "record", "replay"}},
      {"environment", {"obstacles"}},
      {"environment.obstacles[]",
       {"type", "name", "center", "axis", "radius", "length", "bend_radius", "bend_angle", "rpy",
        "stiffness", "mu", "appear", "disappear", "law", "exponent", "size", "diamond", "inclusion"}},
      {"environment.obstacles[].diamond", {"diagonal_x", "diagonal_y", "height", "top"}},
      {"environment.obstacles[].inclusion", {"stiffness", "point", "axis", "width"}},
      {"plant",
       {"ideal", "gravity", "mu", "backlash", "servo", "load_cells", "tracker", "tip_force_sensor",
        "tip_wrench", "probe_radius"}},
      {"plant.servo", {"kp", "kd", "velocity_limit", "acceleration_limit"}},
      {"plant.load_cells", {"noise", "offset"}},
      {"plant.tracker",
       {"enabled", "bias_position_rms", "bias_angle_rms", "jitter_position_rms", "jitter_angle_rms",
        "latency", "dropout_rate", "five_dof"}},
      {"plant.tip_wrench", {"wrench", "start", "stop"}},
      {"controller", {"type", "csc", "compensation", "teleop", "fixture", "reaction", "hybrid"}},
      {"controller.hybrid",
       {"contact", "force", "motion", "gains", "source", "engage", "contact_loss"}},
      {"controller.hybrid.contact", {"type", "direction", "line"}},
      {"controller.hybrid.force", {"unit", "setpoints", "settle_window"}},
      {"controller.hybrid.force.setpoints[]", {"time", "force", "ramp"}},
      {"controller.hybrid.motion",
       {"type", "gain", "raster", "speed", "transit_speed", "settle_time"}},
      {"controller.hybrid.motion.raster", {"center", "along", "across", "length", "width", "lines"}},
      {"controller.hybrid.gains", {"kp_force", "ki_force", "integral_limit", "feed_forward_time_constant"}},
      {"controller.hybrid.source",
       {"type", "table", "force_calibration", "scan", "capstan_friction", "direction_band"}},
      {"controller.hybrid.source.scan", {"delta_min", "delta_max", "sweep_time"}},
      {"controller.hybrid.engage",
       {"on", "threshold", "approach_speed", "max_approach_time", "disengage_time"}},
      {"controller.hybrid.contact_loss",
       {"action", "threshold", "time", "retract_distance", "retract_speed"}},
      {"controller.csc", {"kp", "kd"}},
      {"controller.teleop",
       {"v_max", "v_min", "eps_p", "lambda_p", "omega_max", "omega_min", "eps_o", "lambda_o",
        "task", "joint_limit_weights", "q_dot_max"}},
      {"controller.fixture", {"type", "kd"}},
      {"trajectory",
       {"type", "from", "to", "waypoints", "start", "duration", "coordinate", "amplitude",
        "frequency"}},
      {"master",
       {"type", "file", "targets", "hold", "scale", "R_0mb", "R_t", "rotation_frame",
        "fixed_orientation"}},
      {"master.targets[]", {"position", "rpy", "rotation"}},
      {"checks[]", {"name", "metric", "op", "limit"}},
      {"sensing", {"collision"}},
      {"sensing.collision",
       {"enabled", "detectors", "threshold", "window_q", "filter_window", "epsilon",
        "epsilon_floor", "epsilon_gain", "zeta", "zeta_alpha", "gate_wait_s", "baseline_time", "baseline_cusum_weight", "cusum_drift", "cusum_limit",
        "distal_explains_s", "onset_explains_s", "proximal_onset_keeps_s", "locate_from_onset", "contact_onset_search_s", "contact_onset_search_after_s",
        "jfd_onset_fraction", "jfd_onset_extrapolate", "locate", "contact_model", "contact_exclude_free", "locate_with_load_cells", "identify_with_load_cells", "reaction",
        "stop_affected", "rearm_s", "jfd", "displacement"}},
      {"sensing.collision.displacement", {"segments", "threshold", "window_s", "average", "max_travel", "window_q"}},
      {"sensing.collision.jfd",
       {"model", "xi_floor", "friction_fraction", "residual_fraction", "load_cell_noise", "alpha", "window_q"}},
  };
  return maps;
}

/// Keys whose value is a list (schema path of the list itself).
const std::set<std::string>& schema_lists() {
  static const std::set<std::string> lists = {"environment.obstacles", "master.targets", "checks",
                                              "metrics", "controller.hybrid.force.setpoints"};
  return lists;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

const std::vector<std::string>& allowed_keys(const std::string& schema_path) {
  return schema_maps().at(schema_path);
}

std::uint64_t read_seed(const Context& c, const Field& f) {
  const std::string s = read_string(c, f);
  const bool digits = !s.empty() && s.size() <= 20 && std::all_of(s.begin(), s.end(), [](char ch) {
    return ch >= '0' && ch <= '9';
  });
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = digits ? std::strtoull(s.c_str(), &end, 10) : 0;
  if (!digits || errno == ERANGE || f.node.Tag() == "!") {
    fail(c, f, "must be an integer from 0 to 18446744073709551615 (got " + describe(f.node) + ")");
  }
  return static_cast<std::uint64_t>(v);
}

// ---- lists ----

/// A rotation given as [roll, pitch, yaw] (angles) or as a 3 x 3 matrix (3 rows).
Mat3 read_rotation(const Context& c, const Field& f) {
  if (f.node.IsSequence() && f.node.size() == 3 && f.node[0].IsSequence())
    return read_rotation_matrix(c, f);
  return rpy_matrix(read_rpy(c, f));
}

// ---- the robot and its coordinates ----

double read_coordinate(const Context& c, const Field& f, const std::string& name,
                       Sign sign = Sign::kAny) {
  return detail::is_angle_coordinate(name) ? read_angle(c, f, sign) : read_length(c, f, sign);
}

/// A configuration in Psi order: a list of n values, or a mapping {name: value} (others at home).
VecX read_configuration(const Context& c, const Field& f, const model::Robot& robot) {
  const std::vector<std::string>& names = robot.psi_names();
  const size_t n = names.size();
  VecX psi = robot.psi_home();
  if (f.node.IsMap()) {
    const MapReader m(c, f, names);
    for (size_t i = 0; i < n; ++i) {
      if (const auto v = m.optional(names[i]))
        psi[static_cast<Eigen::Index>(i)] = read_coordinate(c, *v, names[i]);
    }
    return psi;
  }
  const std::string what = "a list of " + std::to_string(n) + " values, one per coordinate of " +
                           robot.name() + " [" + join(names) +
                           "], or a mapping {coordinate: value}";
  const std::vector<Field> items = read_list(c, f, what);
  if (items.size() != n)
    fail(c, f, "must be " + what + " (got " + std::to_string(items.size()) + " values)");
  for (size_t i = 0; i < n; ++i)
    psi[static_cast<Eigen::Index>(i)] = read_coordinate(c, items[i], names[i]);
  return psi;
}

constexpr const char* kBuiltinDataPrefix = "builtin:data/";

/// The embedded text of a built-in data file "builtin:data/<name>.csv", or nullptr.
const char* builtin_data_text(const std::string& path) {
  if (path.rfind(kBuiltinDataPrefix, 0) != 0 || !path.ends_with(".csv")) return nullptr;
  const std::string name = path.substr(std::string(kBuiltinDataPrefix).size(),
                                       path.size() - std::string(kBuiltinDataPrefix).size() - 4);
  for (int i = 0; i < detail::kNumBuiltinMasterDatas; ++i) {
    if (name == detail::kBuiltinMasterDataNames[i]) return detail::kBuiltinMasterDataYaml[i];
  }
  return nullptr;
}

std::string folder_of(const std::string& path);

/// A path given in field f, relative to the folder of the file f was written in (a base's
/// field, under extends, is relative to the base; a --set value to the scenario's folder).
std::string resolve_path(const Context& c, const Field& f, const std::string& path) {
  const bool overridden = std::any_of(c.overrides.begin(), c.overrides.end(),
                                      [&](const auto& o) { return model::yaml::covers(o.first, f.path); });
  const std::string& source = overridden ? c.source : model::yaml::source_of(c, f.path);
  const bool builtin = source.rfind("builtin:", 0) == 0;
  // A built-in scenario's data file (data/x.csv) is the embedded copy of scenarios/data/x.csv.
  if (path.rfind("builtin:", 0) == 0) return path;
  if (builtin && path.rfind("data/", 0) == 0) return "builtin:" + path;
  const std::string base_dir = source == c.source ? c.base_dir : builtin ? std::string() : folder_of(source);
  fs::path p(path);
  if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  return (ec ? p : abs).lexically_normal().string();
}

model::Robot read_robot(const Context& c, const Field& f, std::string& robot_out) {
  const std::string value = read_string(c, f);
  const std::vector<std::string> presets = model::builtin_robot_names();
  if (std::find(presets.begin(), presets.end(), value) != presets.end()) {
    robot_out = value;
    return model::builtin_robot(value);
  }
  const std::string path = resolve_path(c, f, value);
  std::error_code ec;
  if (value.empty() || !fs::is_regular_file(path, ec)) {
    fail(c, f,
         "unknown robot '" + value + "': not a built-in robot (" + join(presets) +
             ") and no file " + path);
  }
  try {
    model::Robot robot = model::load_robot_file(path);
    robot_out = path;
    return robot;
  } catch (const InputError& e) {
    fail(c, f, "cannot load the robot description: " + std::string(e.what()));
  }
}

// ---- sections ----

void read_rates(const Context& c, const Field& f, Rates& r) {
  const MapReader m(c, f, allowed_keys("rates"));
  const std::vector<std::pair<const char*, double*>> items = {
      {"joint", &r.joint},   {"config", &r.config}, {"tracker", &r.tracker}, {"force", &r.force},
      {"master", &r.master}, {"record", &r.record}, {"replay", &r.replay}};
  std::map<std::string, Field> given;
  for (const auto& [key, out] : items) {
    if (const auto x = m.optional(key)) {
      *out = read_si(c, *x, Sign::kPositive);
      given.emplace(key, *x);
    }
  }
  for (const auto& [key, out] : items) {
    if (std::string(key) == "joint") continue;
    const double ratio = r.joint / *out;
    const double nearest = std::round(ratio);
    if (nearest < 1.0 || std::abs(ratio - nearest) > kRateTolerance * ratio) {
      const auto it = given.find(key);
      const Field where = it != given.end() ? it->second : m.field();
      const std::string path = it != given.end() ? where.path : child_path(f.path, key);
      fail(c, where.line, path,
           "must divide the joint rate " + fmt(r.joint) + " Hz (got " + fmt(*out) + " Hz: " +
               fmt(r.joint) + " / " + fmt(*out) + " = " + fmt(ratio) + " is not a whole number)");
    }
  }
}

ObstacleSpec read_obstacle(const Context& c, const Field& f, size_t index) {
  if (!f.node.IsMap()) fail(c, f, "must be a mapping with a type (got " + describe(f.node) + ")");
  const YAML::Node type_node = f.node["type"];
  if (!type_node.IsDefined()) fail(c, f.line, f.path + ".type", "required field is missing");
  const Field type_field{type_node, f.path + ".type", line_of(type_node, f.line)};
  static const std::vector<std::pair<std::string, std::vector<std::string>>> kinds = {
      {"sphere", {"center", "radius"}},
      {"cylinder", {"center", "axis", "radius", "length"}},
      {"plane", {"center", "axis"}},
      {"straight_tube", {"center", "axis", "radius", "length"}},
      {"curved_tube", {"center", "rpy", "radius", "bend_radius", "bend_angle"}},
      {"block", {"center", "rpy", "size", "inclusion"}},
      {"diamond_block", {"center", "rpy", "size", "diamond", "inclusion"}},
  };
  std::vector<std::string> kind_names;
  const std::vector<std::string>* geometry = nullptr;
  for (const auto& [name, keys] : kinds) {
    kind_names.push_back(name);
    if (name == type_node.Scalar()) geometry = &keys;
  }
  ObstacleSpec o;
  o.type = read_choice(c, type_field, "obstacle type", kind_names);
  std::vector<std::string> allowed = {"type", "name", "stiffness", "mu", "appear", "disappear", "law", "exponent"};
  allowed.insert(allowed.end(), geometry->begin(), geometry->end());
  const MapReader m(c, f, allowed);
  o.name = o.type + std::to_string(index + 1);
  if (const auto x = m.optional("name")) o.name = read_string(c, *x);
  if (o.type != "curved_tube") o.center = read_position(c, m.required("center"));
  if (const auto x = m.optional("center")) o.center = read_position(c, *x);
  if (o.type == "plane") {
    o.axis = read_unit_axis(c, m.required("axis", "the unit normal toward the free side"));
  } else if (const auto x = m.optional("axis")) {
    o.axis = read_unit_axis(c, *x);
  }
  const bool block = o.type == "block" || o.type == "diamond_block";
  if (o.type != "plane" && !block) o.radius = read_length(c, m.required("radius"), Sign::kPositive);
  if (block) {
    const Field sf = m.required("size", "the full extents [x, y, depth] of the block");
    o.size = read_position(c, sf);
    if (!(o.size.minCoeff() > 0.0)) fail(c, sf, "must be positive in every component");
    if (const auto x = m.optional("rpy")) o.rpy = read_rpy(c, *x);
    if (o.type == "diamond_block") {
      const Field df = m.required("diamond", "diagonal_x, diagonal_y, height (and top)");
      const MapReader dm(c, df, allowed_keys("environment.obstacles[].diamond"));
      o.diamond_diagonals.x() = read_length(c, dm.required("diagonal_x"), Sign::kPositive);
      o.diamond_diagonals.y() = read_length(c, dm.required("diagonal_y"), Sign::kPositive);
      o.diamond_height = read_length(c, dm.required("height"), Sign::kPositive);
      if (const auto x = dm.optional("top")) {
        o.diamond_top = read_si(c, *x, Sign::kNonNegative);
        if (!(o.diamond_top < 1.0)) fail(c, *x, "must be in [0, 1) (got " + fmt(o.diamond_top) + ")");
      }
      if (o.diamond_diagonals.x() > o.size.x() || o.diamond_diagonals.y() > o.size.y()) {
        fail(c, df, "the diamond must fit on the top face of the block (size " + fmt(o.size.x()) + " x " +
                        fmt(o.size.y()) + " m)");
      }
    }
    if (const auto inc = m.optional("inclusion")) {
      const MapReader im(c, *inc, allowed_keys("environment.obstacles[].inclusion"));
      o.inclusion_stiffness = read_si(c, im.required("stiffness"), Sign::kPositive);
      if (const auto x = im.optional("point")) o.inclusion_point = read_position(c, *x);
      if (const auto x = im.optional("axis")) {
        o.inclusion_axis = read_unit_axis(c, *x);
        if (std::abs(o.inclusion_axis.z()) > 1e-9) fail(c, *x, "must be parallel to the top face (z = 0)");
      }
      if (const auto x = im.optional("width")) o.inclusion_width = read_length(c, *x, Sign::kPositive);
    }
  }
  if (o.type == "straight_tube") {
    o.length = read_length(c, m.required("length"), Sign::kPositive);
  } else if (const auto x = m.optional("length")) {
    o.length = read_length(c, *x, Sign::kNonNegative);  // cylinder: 0 is infinite
  }
  if (o.type == "curved_tube") {
    o.bend_radius = read_length(c, m.required("bend_radius"), Sign::kPositive);
    o.bend_angle = read_angle(c, m.required("bend_angle"), Sign::kPositive);
    if (!(o.bend_radius > o.radius)) {
      fail(c, *m.optional("bend_radius"),
           "must exceed the tube radius (got " + fmt(o.bend_radius) + " m, radius " +
               fmt(o.radius) + " m)");
    }
    if (const auto x = m.optional("rpy")) o.rpy = read_rpy(c, *x);
  }
  if (const auto x = m.optional("stiffness")) o.stiffness = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("mu")) o.mu = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("law")) o.law = read_choice(c, *x, "contact law", {"linear", "hunt_crossley"});
  if (const auto x = m.optional("exponent")) {
    o.exponent = read_si(c, *x, Sign::kPositive);
    if (!(o.exponent > 1.0 && o.exponent <= 3.0)) fail(c, *x, "must be in (1, 3] (got " + fmt(o.exponent) + ")");
  }
  if (o.inclusion_stiffness > 0.0 && !(o.stiffness > 0.0)) {
    fail(c, *m.optional("inclusion"), "an embedded tube needs a soft block (stiffness > 0)");
  }
  if (const auto x = m.optional("appear")) o.appear = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("disappear")) {
    o.disappear = read_si(c, *x, Sign::kPositive);
    if (!(o.disappear > o.appear)) {
      fail(c, *x,
           "must be after appear (got disappear " + fmt(o.disappear) + " s, appear " +
               fmt(o.appear) + " s)");
    }
  }
  return o;
}

void read_environment(const Context& c, const Field& f, std::vector<ObstacleSpec>& obstacles) {
  const MapReader m(c, f, allowed_keys("environment"));
  if (const auto x = m.optional("obstacles")) {
    if (x->node.IsNull()) return;
    const std::vector<Field> items = read_list(c, *x, "a list of obstacles");
    std::map<std::string, size_t> names;
    for (size_t i = 0; i < items.size(); ++i) {
      obstacles.push_back(read_obstacle(c, items[i], i));
      const auto [it, fresh] = names.emplace(obstacles.back().name, i);
      if (!fresh) {
        fail(c, line_of(items[i].node["name"], items[i].line), items[i].path + ".name",
             "duplicate obstacle name '" + obstacles.back().name + "' (already the name of " +
                 index_path(x->path, it->second) + ")");
      }
    }
  }
}

void read_plant(const Context& c, const Field& f, PlantSpec& p) {
  const MapReader m(c, f, allowed_keys("plant"));
  if (const auto x = m.optional("ideal")) p.ideal = read_bool(c, *x);
  if (const auto x = m.optional("gravity")) p.gravity = read_bool(c, *x);
  if (const auto x = m.optional("mu")) p.mu = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("backlash")) p.backlash = read_length(c, *x, Sign::kNonNegative);
  if (const auto s = m.optional("servo")) {
    const MapReader sm(c, *s, allowed_keys("plant.servo"));
    if (const auto x = sm.optional("kp")) p.servo_kp = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = sm.optional("kd")) p.servo_kd = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = sm.optional("velocity_limit"))
      p.servo_velocity_limit = read_length(c, *x, Sign::kNonNegative);
    if (const auto x = sm.optional("acceleration_limit")) {
      p.servo_acceleration_limit = read_length(c, *x, Sign::kNonNegative);
    }
  }
  if (const auto l = m.optional("load_cells")) {
    const MapReader lm(c, *l, allowed_keys("plant.load_cells"));
    if (const auto x = lm.optional("noise")) p.load_cell_noise = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = lm.optional("offset")) p.load_cell_offset = read_si(c, *x);
  }
  if (const auto t = m.optional("tracker")) {
    const MapReader tm(c, *t, allowed_keys("plant.tracker"));
    TrackerSpec& k = p.tracker;
    if (const auto x = tm.optional("enabled")) k.enabled = read_bool(c, *x);
    if (const auto x = tm.optional("bias_position_rms"))
      k.bias_position_rms = read_length(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("bias_angle_rms"))
      k.bias_angle_rms = read_angle(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("jitter_position_rms")) {
      k.jitter_position_rms = read_length(c, *x, Sign::kNonNegative);
    }
    if (const auto x = tm.optional("jitter_angle_rms"))
      k.jitter_angle_rms = read_angle(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("latency")) k.latency = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("dropout_rate")) {
      k.dropout_rate = read_si(c, *x, Sign::kNonNegative);
      if (!(k.dropout_rate < 1.0))
        fail(c, *x, "must be a probability below 1 (got " + x->node.Scalar() + ")");
    }
    if (const auto x = tm.optional("five_dof")) k.five_dof = read_bool(c, *x);
  }
  if (const auto x = m.optional("tip_force_sensor")) p.tip_force_sensor = read_bool(c, *x);
  if (const auto x = m.optional("probe_radius")) p.probe_radius = read_length(c, *x, Sign::kNonNegative);
  if (const auto w = m.optional("tip_wrench")) {
    const MapReader wm(c, *w, allowed_keys("plant.tip_wrench"));
    const std::vector<Field> items = read_list(
        c, wm.required("wrench"), "a list of 6 numbers [fx, fy, fz, mx, my, mz] (N, N m)", 6);
    for (int i = 0; i < 6; ++i) p.tip_wrench[i] = read_si(c, items[static_cast<size_t>(i)]);
    if (const auto x = wm.optional("start"))
      p.tip_wrench_start = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = wm.optional("stop")) {
      p.tip_wrench_stop = read_si(c, *x, Sign::kPositive);
      if (!(p.tip_wrench_stop > p.tip_wrench_start)) {
        fail(c, *x,
             "must be after start (got stop " + fmt(p.tip_wrench_stop) + " s, start " +
                 fmt(p.tip_wrench_start) + " s)");
      }
    }
  }
}

int read_count(const Context& c, const Field& f, int min, int max) {
  const double v = read_number(c, f);
  if (v != std::floor(v) || v < min || v > max) {
    fail(c, f, "must be a whole number from " + std::to_string(min) + " to " +
                   std::to_string(max) + " (got " + f.node.Scalar() + ")");
  }
  return static_cast<int>(v);
}

/// A direction (any non-zero length; normalised).
Vec3 read_direction(const Context& c, const Field& f) {
  const std::vector<Field> items = read_list(c, f, "a list of 3 numbers [x, y, z]", 3);
  const Vec3 v(read_number(c, items[0]), read_number(c, items[1]), read_number(c, items[2]));
  const double n = v.norm();
  if (!(n > 1e-12)) fail(c, f, "must be a non-zero direction (got [0, 0, 0])");
  return std::abs(n - 1.0) < 1e-14 ? v : Vec3(v / n);
}

// controller.hybrid (HybridSpec): forces in the unit of force.unit (N or g).
void read_hybrid(const Context& c, const Field& f, HybridSpec& h) {
  constexpr double kGram = 9.80665e-3;  // [N] per gram-force
  const MapReader m(c, f, allowed_keys("controller.hybrid"));
  double force_unit = 1.0;
  auto read_force = [&](const Field& x, Sign sign) { return read_si(c, x, sign) * force_unit; };
  if (const auto cf = m.optional("contact")) {
    const MapReader cm(c, *cf, allowed_keys("controller.hybrid.contact"));
    if (const auto x = cm.optional("type"))
      h.contact = read_choice(c, *x, "contact type", {"point", "line", "plane"});
    if (const auto x = cm.optional("direction")) h.direction = read_direction(c, *x);
    if (h.contact != "line") cm.forbid("line", "applies to a line contact only");
    if (const auto x = cm.optional("line")) {
      const Vec3 l = read_direction(c, *x);
      const Vec3 o = l - l.dot(h.direction) * h.direction;
      if (!(o.norm() > 1e-6)) fail(c, *x, "must not be parallel to the pressing direction");
      h.line = o.normalized();
    } else if (h.contact == "line") {
      fail(c, cm.field().line, child_path(cf->path, "line"),
           "required field is missing (a line contact needs its line direction)");
    }
  }
  if (const auto ff = m.optional("force")) {
    const MapReader fm(c, *ff, allowed_keys("controller.hybrid.force"));
    if (const auto x = fm.optional("unit"))
      force_unit = read_choice(c, *x, "force unit", {"N", "g"}) == "g" ? kGram : 1.0;
    if (const auto x = fm.optional("settle_window"))
      h.settle_window = read_si(c, *x, Sign::kPositive);
    const Field sf = fm.required("setpoints", "a list of {time, force, ramp}");
    const std::vector<Field> items = read_list(c, sf, "a list of {time, force, ramp} set-points");
    if (items.empty()) fail(c, sf, "needs at least one set-point");
    h.force.clear();
    for (const Field& item : items) {
      const MapReader pm(c, item, allowed_keys("controller.hybrid.force.setpoints[]"));
      ForceSetpoint p;
      const Field tf = pm.required("time");
      p.time = read_si(c, tf, Sign::kNonNegative);
      p.force = read_force(pm.required("force"), Sign::kNonNegative);
      if (const auto x = pm.optional("ramp")) p.ramp = read_si(c, *x, Sign::kNonNegative);
      if (!h.force.empty()) {
        const ForceSetpoint& q = h.force.back();
        if (!(p.time > q.time)) {
          fail(c, tf, "must be after the previous set-point's time (got " + fmt(p.time) +
                          " s after " + fmt(q.time) + " s)");
        }
        if (!(p.time >= q.time + q.ramp)) {
          fail(c, tf, "starts before the previous set-point's ramp ends (" + fmt(q.time) +
                          " s + " + fmt(q.ramp) + " s)");
        }
      }
      h.force.push_back(p);
    }
  } else {
    fail(c, m.field().line, child_path(f.path, "force"),
         "required field is missing (the force set-point profile)");
  }
  if (const auto mf = m.optional("motion")) {
    const MapReader mm(c, *mf, allowed_keys("controller.hybrid.motion"));
    if (const auto x = mm.optional("type"))
      h.motion = read_choice(c, *x, "motion type", {"hold", "trajectory", "raster"});
    if (const auto x = mm.optional("gain")) h.motion_gain = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = mm.optional("speed")) h.speed = read_length(c, *x, Sign::kPositive);
    if (const auto x = mm.optional("transit_speed"))
      h.transit_speed = read_length(c, *x, Sign::kPositive);
    if (const auto x = mm.optional("settle_time")) h.settle_time = read_si(c, *x, Sign::kNonNegative);
    if (h.motion != "raster") {
      const std::string why = "applies to motion type raster only";
      for (const char* key : {"raster", "speed", "transit_speed", "settle_time"}) mm.forbid(key, why);
    } else {
      const Field rf = mm.required("raster", "{center, along, across, length, width, lines}");
      const MapReader rm(c, rf, allowed_keys("controller.hybrid.motion.raster"));
      h.raster_center = read_position(c, rm.required("center"));
      if (const auto x = rm.optional("along")) h.raster_along = read_direction(c, *x);
      if (const auto x = rm.optional("across")) {
        h.raster_across = read_direction(c, *x);
        if (!((h.raster_across - h.raster_across.dot(h.raster_along) * h.raster_along).norm() > 1e-6))
          fail(c, *x, "must not be parallel to along");
      }
      h.raster_length = read_length(c, rm.required("length"), Sign::kPositive);
      if (const auto x = rm.optional("width")) h.raster_width = read_length(c, *x, Sign::kNonNegative);
      if (const auto x = rm.optional("lines")) h.raster_lines = read_count(c, *x, 1, 1000);
    }
  }
  if (const auto gf = m.optional("gains")) {
    const MapReader gm(c, *gf, allowed_keys("controller.hybrid.gains"));
    if (const auto x = gm.optional("kp_force")) h.kp_force = read_si(c, *x, Sign::kPositive);
    if (const auto x = gm.optional("ki_force")) h.ki_force = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = gm.optional("integral_limit"))
      h.integral_limit = read_si(c, *x, Sign::kPositive);
    if (const auto x = gm.optional("feed_forward_time_constant"))
      h.feed_forward_time_constant = read_si(c, *x, Sign::kNonNegative);
  }
  if (const auto sf = m.optional("source")) {
    const MapReader sm(c, *sf, allowed_keys("controller.hybrid.source"));
    if (const auto x = sm.optional("type"))
      h.source = read_choice(c, *x, "force source", {"intrinsic", "tip_sensor"});
    if (h.source != "intrinsic") {
      const std::string why = "applies to the intrinsic force source only";
      for (const char* key : {"table", "force_calibration", "scan", "capstan_friction", "direction_band"})
        sm.forbid(key, why);
    }
    if (const auto x = sm.optional("table")) h.table = read_choice(c, *x, "table", {"scan", "none"});
    if (const auto x = sm.optional("force_calibration")) h.force_calibration = read_bool(c, *x);
    if (const auto x = sm.optional("capstan_friction")) {
      h.capstan_friction = read_bool(c, *x);
      if (h.capstan_friction && h.table != "scan") fail(c, *x, "needs table: scan (it is identified from the tables)");
    }
    if (const auto x = sm.optional("direction_band"))
      h.direction_band = read_angle(c, *x, Sign::kNonNegative);
    if (const auto x = sm.optional("scan")) {
      if (h.table != "scan") fail(c, *x, "applies to table: scan only");
      const MapReader cm(c, *x, allowed_keys("controller.hybrid.source.scan"));
      if (const auto y = cm.optional("delta_min")) h.scan_delta_min = read_angle(c, *y);
      if (const auto y = cm.optional("delta_max")) h.scan_delta_max = read_angle(c, *y);
      if (const auto y = cm.optional("sweep_time")) h.scan_sweep_time = read_si(c, *y, Sign::kPositive);
      if (!(h.scan_delta_min < h.scan_delta_max)) {
        fail(c, *x, "delta_min must be below delta_max (got " + fmt(h.scan_delta_min) + " rad, " +
                        fmt(h.scan_delta_max) + " rad)");
      }
    }
  }
  if (const auto ef = m.optional("engage")) {
    const MapReader em(c, *ef, allowed_keys("controller.hybrid.engage"));
    if (const auto x = em.optional("on")) h.engage = read_choice(c, *x, "engage mode", {"contact", "start"});
    if (h.engage != "contact") {
      const std::string why = "applies to engage on: contact only";
      for (const char* key : {"threshold", "approach_speed", "max_approach_time"}) em.forbid(key, why);
    }
    if (const auto x = em.optional("threshold")) h.engage_threshold = read_force(*x, Sign::kPositive);
    if (const auto x = em.optional("approach_speed"))
      h.approach_speed = read_length(c, *x, Sign::kPositive);
    if (const auto x = em.optional("max_approach_time"))
      h.max_approach_time = read_si(c, *x, Sign::kPositive);
    if (const auto x = em.optional("disengage_time"))
      h.disengage_time = read_si(c, *x, Sign::kPositive);
  }
  if (const auto lf = m.optional("contact_loss")) {
    const MapReader lm(c, *lf, allowed_keys("controller.hybrid.contact_loss"));
    if (const auto x = lm.optional("action"))
      h.on_contact_loss = read_choice(c, *x, "contact-loss action", {"hold", "retract"});
    if (const auto x = lm.optional("threshold")) h.loss_threshold = read_force(*x, Sign::kNonNegative);
    if (const auto x = lm.optional("time")) h.loss_time = read_si(c, *x, Sign::kPositive);
    if (const auto x = lm.optional("retract_distance"))
      h.retract_distance = read_length(c, *x, Sign::kNonNegative);
    if (const auto x = lm.optional("retract_speed"))
      h.retract_speed = read_length(c, *x, Sign::kPositive);
  }
  if (h.engage == "contact" && !(h.loss_threshold < h.engage_threshold)) {
    // Where to point: the loss threshold if it was given, else the engage threshold.
    std::optional<Field> at;
    if (const auto lf = m.optional("contact_loss")) at = MapReader(c, *lf, allowed_keys("controller.hybrid.contact_loss")).optional("threshold");
    if (!at) {
      if (const auto ef = m.optional("engage")) at = MapReader(c, *ef, allowed_keys("controller.hybrid.engage")).optional("threshold");
    }
    const std::string rule = "contact_loss.threshold (" + fmt(h.loss_threshold) +
                             " N) must be below engage.threshold (" + fmt(h.engage_threshold) + " N)";
    if (at) fail(c, *at, rule);
    fail(c, f, rule);
  }
}

void read_controller(const Context& c, const Field& f, ControllerSpec& k) {
  const MapReader m(c, f, allowed_keys("controller"));
  if (const auto x = m.optional("type"))
    k.type = read_choice(c, *x, "controller type", {"joint", "csc", "teleop", "hybrid"});
  if (const auto x = m.optional("hybrid")) {
    read_hybrid(c, *x, k.hybrid);
  } else if (k.type == "hybrid") {
    fail(c, f.line, child_path(f.path, "hybrid"),
         "required field is missing (type hybrid needs its contact, force set-points, motion and "
         "force source)");
  }
  if (const auto s = m.optional("csc")) {
    const MapReader sm(c, *s, allowed_keys("controller.csc"));
    if (const auto x = sm.optional("kp")) k.csc_kp = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = sm.optional("kd")) k.csc_kd = read_si(c, *x, Sign::kNonNegative);
  }
  if (const auto x = m.optional("compensation")) k.compensation = read_bool(c, *x);
  if (const auto t = m.optional("teleop")) {
    const MapReader tm(c, *t, allowed_keys("controller.teleop"));
    if (const auto x = tm.optional("v_max")) k.v_max = read_length(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("v_min")) k.v_min = read_length(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("eps_p")) k.eps_p = read_length(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("lambda_p")) k.lambda_p = read_si(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("omega_max")) k.omega_max = read_angle(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("omega_min"))
      k.omega_min = read_angle(c, *x, Sign::kNonNegative);
    if (const auto x = tm.optional("eps_o")) k.eps_o = read_angle(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("lambda_o")) k.lambda_o = read_si(c, *x, Sign::kPositive);
    if (const auto x = tm.optional("task"))
      k.task = read_choice(c, *x, "task", {"full", "five_dof", "prioritized"});
    if (const auto x = tm.optional("joint_limit_weights")) k.joint_limit_weights = read_bool(c, *x);
    if (const auto x = tm.optional("q_dot_max")) k.q_dot_max = read_length(c, *x, Sign::kPositive);
    if (!(k.v_min <= k.v_max)) {
      fail(c, *tm.optional(tm.optional("v_min") ? "v_min" : "v_max"),
           "v_min must not exceed v_max (got v_min " + fmt(k.v_min) + " m/s, v_max " +
               fmt(k.v_max) + " m/s)");
    }
    if (!(k.omega_min <= k.omega_max)) {
      fail(c, *tm.optional(tm.optional("omega_min") ? "omega_min" : "omega_max"),
           "omega_min must not exceed omega_max (got omega_min " + fmt(k.omega_min) +
               " rad/s, omega_max " + fmt(k.omega_max) + " rad/s)");
    }
  }
  if (const auto x = m.optional("fixture")) {
    const MapReader fm(c, *x, allowed_keys("controller.fixture"));
    if (const auto y = fm.optional("type"))
      k.fixture = read_choice(c, *y, "fixture type", {"none", "resectoscope"});
    if (const auto y = fm.optional("kd")) k.fixture_kd = read_si(c, *y, Sign::kNonNegative);
  }
  if (const auto x = m.optional("reaction")) {
    k.reaction = read_choice(c, *x, "reaction", {"none", "stop_segments", "hold"});
  }
}


void read_sensing(const Context& c, const Field& f, const model::Robot& robot, SensingSpec& s, ControllerSpec& k,
                  bool reaction_given) {
  const MapReader m(c, f, allowed_keys("sensing"));
  const auto cf = m.optional("collision");
  if (!cf) return;
  const MapReader cm(c, *cf, allowed_keys("sensing.collision"));
  CollisionSpec& o = s.collision;
  if (const auto x = cm.optional("enabled")) o.enabled = read_bool(c, *x);
  if (const auto x = cm.optional("detectors"))
    o.detectors = read_choice(c, *x, "detectors", {"smd", "jfd", "both", "either"});
  if (const auto x = cm.optional("threshold"))
    o.threshold = read_choice(c, *x, "threshold", {"adaptive", "fixed"});
  if (const auto x = cm.optional("window_q")) o.window_q = read_count(c, *x, 1, 1000);
  if (const auto x = cm.optional("filter_window")) {
    o.filter_window = read_count(c, *x, 3, 127);
    if (o.filter_window % 2 == 0) fail(c, *x, "must be odd (got " + x->node.Scalar() + ")");
  }
  if (const auto x = cm.optional("epsilon")) o.epsilon = read_length(c, *x, Sign::kPositive);
  if (const auto x = cm.optional("epsilon_floor"))
    o.epsilon_floor = read_length(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("epsilon_gain"))
    o.epsilon_gain = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("zeta")) o.zeta = read_angle(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("zeta_alpha")) {
    o.zeta_alpha = read_si(c, *x, Sign::kPositive);
    if (!(o.zeta_alpha > 1.0)) fail(c, *x, "must be > 1 (IV.15) (got " + fmt(o.zeta_alpha) + ")");
  }
  if (const auto x = cm.optional("gate_wait_s")) o.gate_wait_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("baseline_time"))
    o.baseline_time = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("baseline_cusum_weight")) {
    o.baseline_cusum_weight = read_si(c, *x, Sign::kNonNegative);
    if (!(o.baseline_cusum_weight <= 1.0)) {
      fail(c, *x, "must be in [0, 1] (a fraction of the baseline's weight; got " +
                      fmt(o.baseline_cusum_weight) + ")");
    }
  }
  if (const auto x = cm.optional("locate")) o.locate = read_bool(c, *x);
  if (const auto x = cm.optional("contact_model")) {
    const std::vector<std::string> models{"auto", "base", "world", "normal", "elastic"};
    if (x->node.IsSequence()) {  // one per segment
      o.contact_models.clear();
      for (const Field& item : read_list(c, *x, "contact models, one per segment")) {
        o.contact_models.push_back(read_choice(c, item, "contact model", models));
      }
      const size_t segments = robot.segment_stages().size();
      if (o.contact_models.size() != segments) {
        fail(c, *x, "has " + std::to_string(o.contact_models.size()) + " contact models, robot '" + robot.name() +
                        "' has " + std::to_string(segments) + " segments: give one per segment, or one for all");
      }
    } else {
      o.contact_model = read_choice(c, *x, "contact model", models);
      o.contact_models.clear();  // one model for every segment
    }
  }
  if (const auto x = cm.optional("contact_exclude_free")) o.contact_exclude_free = read_bool(c, *x);
  if (const auto x = cm.optional("locate_with_load_cells")) o.locate_with_load_cells = read_bool(c, *x);
  if (const auto x = cm.optional("identify_with_load_cells")) o.identify_with_load_cells = read_bool(c, *x);
  if (const auto x = cm.optional("jfd_onset_extrapolate")) o.jfd_onset_extrapolate = read_bool(c, *x);
  if (const auto x = cm.optional("stop_affected")) o.stop_affected = read_bool(c, *x);
  if (const auto x = cm.optional("rearm_s")) o.rearm_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("cusum_drift")) {
    o.cusum_drift = read_si(c, *x, Sign::kPositive);
    if (!(o.cusum_drift < 1.0)) fail(c, *x, "must be below 1 (a fraction of epsilon)");
  }
  if (const auto x = cm.optional("cusum_limit")) o.cusum_limit = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("distal_explains_s"))
    o.distal_explains_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("onset_explains_s"))
    o.onset_explains_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("proximal_onset_keeps_s"))
    o.proximal_onset_keeps_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("locate_from_onset")) o.locate_from_onset = read_bool(c, *x);
  if (const auto x = cm.optional("contact_onset_search_s"))
    o.contact_onset_search_s = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = cm.optional("contact_onset_search_after_s"))
    o.contact_onset_search_after_s = read_si(c, *x, Sign::kNonNegative);
  if (o.contact_onset_search_s + o.contact_onset_search_after_s > 1.5) {
    fail(c, *cm.optional(o.contact_onset_search_after_s > 0.0 ? "contact_onset_search_after_s" : "contact_onset_search_s"),
         "contact_onset_search_s + contact_onset_search_after_s must be at most 1.5 s (the SMD history)");
  }
  if (const auto x = cm.optional("jfd_onset_fraction")) {
    o.jfd_onset_fraction = read_si(c, *x, Sign::kNonNegative);
    if (!(o.jfd_onset_fraction < 1.0)) fail(c, *x, "must be below 1 (a fraction of xi)");
  }
  if (const auto x = cm.optional("reaction")) {
    const std::string r = read_choice(c, *x, "reaction", {"none", "stop_segments", "hold"});
    if (reaction_given && r != k.reaction) {
      fail(c, *x, "contradicts controller.reaction '" + k.reaction + "' (give it once)");
    }
    k.reaction = r;
  }
  if (const auto dsp = cm.optional("displacement")) {
    const MapReader dm(c, *dsp, allowed_keys("sensing.collision.displacement"));
    if (const auto x = dm.optional("segments")) {
      o.displacement_segments.clear();
      o.displacement_segment_index.clear();
      const std::vector<int>& stages = robot.segment_stages();
      std::vector<std::string> names;
      for (int st : stages) names.push_back(robot.stage(st).name);
      for (const Field& item : read_list(c, *x, "segment names")) {
        const std::string name = read_string(c, item);
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) fail(c, item, "unknown segment '" + name + "' of robot '" + robot.name() + "' (" + join(names) + ")");
        const int k = static_cast<int>(it - names.begin());
        if (std::find(o.displacement_segment_index.begin(), o.displacement_segment_index.end(), k) !=
            o.displacement_segment_index.end()) {
          fail(c, item, "segment '" + name + "' is given twice");
        }
        o.displacement_segments.push_back(name);
        o.displacement_segment_index.push_back(k);
      }
    }
    if (const auto x = dm.optional("threshold")) o.displacement_threshold = read_length(c, *x, Sign::kPositive);
    if (const auto x = dm.optional("window_s")) o.displacement_window_s = read_si(c, *x, Sign::kPositive);
    if (const auto x = dm.optional("average")) o.displacement_average = read_count(c, *x, 1, 1000);
    if (const auto x = dm.optional("max_travel")) o.displacement_max_travel = read_length(c, *x, Sign::kPositive);
    if (const auto x = dm.optional("window_q")) o.displacement_window_q = read_count(c, *x, 1, 1000);
  }
  if (const auto j = cm.optional("jfd")) {
    const MapReader jm(c, *j, allowed_keys("sensing.collision.jfd"));
    if (const auto x = jm.optional("model")) o.jfd_model = read_choice(c, *x, "model", {"capstan", "fraction"});
    if (const auto x = jm.optional("xi_floor")) o.jfd_xi_floor = read_si(c, *x, Sign::kNonNegative);
    // The ranges of sensing::JfdOptions::is_valid, checked here to name the field.
    auto below_one = [&](const Field& x, const char* what) {
      const double v = read_si(c, x, Sign::kNonNegative);
      if (!(v < 1.0)) fail(c, x, std::string("must be below 1 (") + what + "; got " + fmt(v) + ")");
      return v;
    };
    if (const auto x = jm.optional("residual_fraction"))
      o.jfd_residual_fraction = below_one(*x, "a fraction of the robot-side force");
    if (const auto x = jm.optional("load_cell_noise"))
      o.jfd_load_cell_noise = read_si(c, *x, Sign::kNonNegative);
    if (const auto x = jm.optional("friction_fraction"))
      o.jfd_friction_fraction = below_one(*x, "a fraction of the measured load");
    if (const auto x = jm.optional("alpha")) {
      o.jfd_alpha = read_si(c, *x, Sign::kPositive);
      if (!(o.jfd_alpha >= 1.0)) fail(c, *x, "must be at least 1 (a margin on the bound; got " + fmt(o.jfd_alpha) + ")");
    }
    if (const auto x = jm.optional("window_q")) o.jfd_window_q = read_count(c, *x, 1, 1000);
  }
}

void read_trajectory(const Context& c, const Field& f, const model::Robot& robot,
                     TrajectorySpec& t) {
  const MapReader m(c, f, allowed_keys("trajectory"));
  if (const auto x = m.optional("type")) {
    t.type = read_choice(c, *x, "trajectory type", {"hold", "quintic", "sinusoid", "waypoints"});
  }
  const std::string why = "does not apply to a " + t.type + " trajectory";
  if (t.type != "quintic") m.forbid("to", why + " (only quintic has a goal)");
  if (t.type != "waypoints") m.forbid("waypoints", why);
  if (t.type != "sinusoid") {
    for (const char* key : {"coordinate", "amplitude", "frequency"})
      m.forbid(key, why + " (only sinusoid)");
  }
  if (t.type == "hold") m.forbid("duration", why + " (it lasts the whole run)");

  if (t.type == "quintic" || t.type == "waypoints") {
    t.from = read_configuration(c, m.required("from"), robot);
  } else if (const auto x = m.optional("from")) {
    t.from = read_configuration(c, *x, robot);
  } else {
    t.from = robot.psi_home();
  }
  if (t.type == "quintic") t.to = read_configuration(c, m.required("to"), robot);
  if (t.type == "waypoints") {
    const Field w = m.required("waypoints");
    const std::vector<Field> items = read_list(c, w, "a list of configurations");
    if (items.empty()) fail(c, w, "needs at least one configuration");
    for (const Field& item : items) t.waypoints.push_back(read_configuration(c, item, robot));
  }
  if (const auto x = m.optional("start")) t.start = read_si(c, *x, Sign::kNonNegative);
  if (const auto x = m.optional("duration")) t.duration = read_si(c, *x, Sign::kPositive);
  if (t.type == "sinusoid") {
    const Field cf = m.required("coordinate", "the name of a coordinate of Psi");
    t.coordinate = read_string(c, cf);
    const std::vector<std::string>& names = robot.psi_names();
    if (std::find(names.begin(), names.end(), t.coordinate) == names.end()) {
      fail(c, cf,
           "unknown coordinate '" + t.coordinate + "' of " + robot.name() +
               " (known: " + join(names) + ")");
    }
    t.amplitude = read_coordinate(c, m.required("amplitude"), t.coordinate, Sign::kNonNegative);
    t.frequency = read_si(c, m.required("frequency"), Sign::kPositive);
  }
}

Pose read_target(const Context& c, const Field& f) {
  const MapReader m(c, f, allowed_keys("master.targets[]"));
  Pose X;
  X.p = read_position(c, m.required("position"));
  const auto rpy = m.optional("rpy");
  const auto rot = m.optional("rotation");
  if (rpy && rot) fail(c, *rot, "give either rpy or rotation, not both");
  if (rpy) X.R = rpy_matrix(read_rpy(c, *rpy));
  if (rot) X.R = read_rotation_matrix(c, *rot);
  return X;
}

void read_master(const Context& c, const Field& f, MasterSpec& ms) {
  const MapReader m(c, f, allowed_keys("master"));
  if (const auto x = m.optional("type"))
    ms.type = read_choice(c, *x, "master type", {"none", "csv", "targets"});
  const std::string why = "does not apply to master type " + ms.type;
  if (ms.type != "csv") m.forbid("file", why);
  if (ms.type != "targets") {
    m.forbid("targets", why);
    m.forbid("hold", why);
  }
  if (ms.type == "csv") {
    const Field ff = m.required("file", "a CSV file of t,x,y,z,qx,qy,qz,qw[,clutch]");
    const std::string value = read_string(c, ff);
    ms.file = resolve_path(c, ff, value);
    std::error_code ec;
    if (ms.file.rfind("builtin:", 0) == 0 ? builtin_data_text(ms.file) == nullptr
                                          : !fs::is_regular_file(ms.file, ec))
      fail(c, ff, "the master CSV file " + ms.file + " does not exist");
    try {
      const std::vector<MasterSample> samples = load_master_csv(ms.file);
      if (samples.empty()) fail(c, ff, "the master CSV file " + ms.file + " has no samples");
    } catch (const InputError& e) { fail(c, ff, "malformed master CSV: " + std::string(e.what())); }
  }
  if (ms.type == "targets") {
    const Field tf = m.required("targets", "a list of {position, rpy} tip poses");
    const std::vector<Field> items = read_list(c, tf, "a list of {position, rpy} tip poses");
    if (items.empty()) fail(c, tf, "needs at least one target");
    for (const Field& item : items) ms.targets.push_back(read_target(c, item));
  }
  if (const auto x = m.optional("hold")) ms.hold = read_si(c, *x, Sign::kPositive);
  if (const auto x = m.optional("scale")) ms.scale = read_si(c, *x, Sign::kPositive);
  if (const auto x = m.optional("R_0mb")) ms.R_0mb = read_rotation(c, *x);
  if (const auto x = m.optional("R_t")) ms.R_t = read_rotation(c, *x);
  if (const auto x = m.optional("rotation_frame")) {
    ms.rotation_frame = read_choice(c, *x, "rotation frame", {"tool", "base"});
  }
  if (const auto x = m.optional("fixed_orientation")) ms.fixed_orientation = read_bool(c, *x);
}

void read_checks(const Context& c, const Field& f, std::vector<CheckSpec>& checks) {
  const std::vector<Field> items = read_list(c, f, "a list of {metric, op, limit} checks");
  for (const Field& item : items) {
    const MapReader m(c, item, allowed_keys("checks[]"));
    CheckSpec k;
    k.metric = read_string(c, m.required("metric", "the name of a metric, e.g. tip.rms_error"));
    if (k.metric.empty()) fail(c, *m.optional("metric"), "must not be empty");
    if (const auto x = m.optional("op"))
      k.op = read_choice(c, *x, "comparison", {"<=", ">=", "<", ">", "=="});
    const Field lf = m.required("limit");
    k.limit = read_si(c, lf);
    k.name = k.metric + " " + k.op + " " + lf.node.Scalar();
    if (const auto x = m.optional("name")) k.name = read_string(c, *x);
    checks.push_back(k);
  }
}

// ---- overrides ----

struct PathStep {
  std::string key;  // empty for an index step
  size_t index = 0;
};

/// "a.b[2].c" -> steps; throws on a malformed path.
std::vector<PathStep> split_path(const std::string& path, const std::string& where) {
  std::vector<PathStep> steps;
  size_t i = 0;
  const auto bad = [&](const std::string& why) { throw InputError(where + ": " + why); };
  while (i < path.size()) {
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) bad("'" + path + "' has a malformed index");
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (!std::all_of(digits.begin(), digits.end(),
                       [](char ch) { return ch >= '0' && ch <= '9'; })) {
        bad("'" + path + "': an index must be a whole number (got '" + digits + "')");
      }
      steps.push_back(PathStep{"", static_cast<size_t>(std::stoul(digits))});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) bad("'" + path + "' has an empty field name");
    steps.push_back(PathStep{key, 0});
    if (end == std::string::npos) break;
    i = end;
    if (path[i] == '.') {
      ++i;
      if (i == path.size()) bad("'" + path + "' ends with '.'");
    }
  }
  if (steps.empty()) bad("the field path is empty");
  return steps;
}

/// Applies one override "key.path=value" to the tree; returns the dotted path it sets.
std::string apply_override(YAML::Node& root, const std::string& arg, const std::string& source) {
  const std::string where = source + ": --set " + arg;
  const size_t eq = arg.find('=');
  if (eq == std::string::npos) throw InputError(where + ": expected key.path=value");
  const std::string path = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  const std::vector<PathStep> steps = split_path(path, where);

  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": " + path + ": the value is not a YAML scalar or flow list (" +
                     e.msg + ")");
  }

  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  std::string schema;  // schema path of the current node
  std::string dotted;  // user path of the current node
  YAML::Node cur = root;
  for (size_t s = 0; s < steps.size(); ++s) {
    const PathStep& st = steps[s];
    const bool last = s + 1 == steps.size();
    if (!st.key.empty()) {
      const auto mit = schema_maps().find(schema);
      if (mit == schema_maps().end()) {
        throw InputError(where + ": " + child_path(dotted, st.key) + ": '" +
                         (dotted.empty() ? "(top)" : dotted) + "' is " +
                         (schema_lists().count(schema)
                              ? "a list (give an index, e.g. " + dotted + "[0])"
                              : "a value, not a group of fields"));
      }
      const std::vector<std::string>& keys = mit->second;
      const std::string next_dotted = child_path(dotted, st.key);
      if (std::find(keys.begin(), keys.end(), st.key) == keys.end()) {
        throw InputError(where + ": " + next_dotted +
                         ": not a field of the scenario (allowed here: " + join(sorted(keys)) +
                         ")");
      }
      if (!cur.IsMap()) {
        if (cur.IsNull()) {
          cur = YAML::Node(YAML::NodeType::Map);
        } else {
          throw InputError(where + ": " + (dotted.empty() ? "(top)" : dotted) +
                           ": must be a mapping to set " + st.key + " in it (got " + describe(cur) +
                           ")");
        }
      }
      schema = child_path(schema, st.key);
      dotted = next_dotted;
      if (last) {
        // An empty value (or null) removes the field: it takes its default again.
        if (value.IsNull()) {
          cur.remove(st.key);
        } else {
          cur[st.key] = value;
        }
        break;
      }
      YAML::Node next = cur[st.key];
      if (!next.IsDefined() || next.IsNull()) {
        cur[st.key] = YAML::Node(schema_lists().count(schema) ? YAML::NodeType::Sequence
                                                              : YAML::NodeType::Map);
        next.reset(cur[st.key]);
      }
      cur.reset(next);
    } else {
      if (!schema_lists().count(schema)) {
        throw InputError(where + ": " + dotted + "[" + std::to_string(st.index) + "]: " + dotted +
                         " is not a list");
      }
      if (!cur.IsSequence() || st.index >= cur.size()) {
        throw InputError(where + ": " + dotted + "[" + std::to_string(st.index) +
                         "]: no such item (" + dotted + " has " +
                         std::to_string(cur.IsSequence() ? cur.size() : 0) + " items)");
      }
      schema += "[]";
      dotted = index_path(dotted, st.index);
      if (last) {
        cur[st.index] = value;
        break;
      }
      YAML::Node next = cur[st.index];
      cur.reset(next);
    }
  }
  return dotted;
}

// ---- emitting ----

/// The shortest decimal text that reads back as exactly v.
std::string num(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f",
                  v);  // whole numbers without an exponent: 1000, not 1e+03
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void emit_vector(YAML::Emitter& e, const double* v, Eigen::Index n) {
  e << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < n; ++i) e << num(v[i]);
  e << YAML::EndSeq;
}

void emit_vec(YAML::Emitter& e, const VecX& v) { emit_vector(e, v.data(), v.size()); }
void emit_vec3(YAML::Emitter& e, const Vec3& v) { emit_vector(e, v.data(), 3); }

void emit_matrix(YAML::Emitter& e, const Mat3& R) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) {
    const Vec3 row = R.row(i).transpose();
    emit_vec3(e, row);
  }
  e << YAML::EndSeq;
}

template <typename T>
void kv(YAML::Emitter& e, const char* key, const T& value) {
  e << YAML::Key << key << YAML::Value << value;
}

void kn(YAML::Emitter& e, const char* key, double value) { kv(e, key, num(value)); }

const std::map<std::string, std::string>& builtin_table() {
  static const std::map<std::string, std::string> table = [] {
    std::map<std::string, std::string> t;
    for (int i = 0; i < detail::kNumBuiltinScenarios; ++i) {
      t[detail::kBuiltinScenarioNames[i]] = detail::kBuiltinScenarioYaml[i];
    }
    return t;
  }();
  return table;
}

std::vector<std::string> builtin_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : builtin_table()) names.push_back(name);
  return names;
}

}  // namespace

std::vector<MasterSample> load_master_csv(const std::string& path) {
  std::ifstream file;
  std::istringstream text;
  if (path.rfind("builtin:", 0) == 0) {
    const char* embedded = builtin_data_text(path);
    if (!embedded) throw InputError(path + ": no such built-in master CSV file");
    text.str(embedded);
  } else {
    file.open(path, std::ios::binary);
    if (!file)
      throw InputError(path + ": cannot read the master CSV file (" + std::strerror(errno) + ")");
  }
  std::istream& in = file.is_open() ? static_cast<std::istream&>(file) : text;
  static const char* const kColumns[] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw", "clutch"};
  std::vector<MasterSample> samples;
  std::string line;
  int line_no = 0;
  bool first_content = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    const auto where = [&](size_t col) {
      return path + ":" + std::to_string(line_no) + ":" + std::to_string(col + 1) + ": ";
    };
    const auto trimmed = [](const std::string& s) {
      const size_t a = s.find_first_not_of(" \t");
      const size_t b = s.find_last_not_of(" \t");
      return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    if (first_content) {
      first_content = false;
      const std::string head = trimmed(cells.empty() ? "" : cells[0]);
      if (!head.empty() && (std::isalpha(static_cast<unsigned char>(head[0])) != 0))
        continue;  // header line
    }
    if (cells.size() != 8 && cells.size() != 9) {
      throw InputError(where(std::min<size_t>(cells.size(), 8)) +
                       "expected 8 or 9 columns t,x,y,z,qx,qy,qz,qw[,clutch] (got " +
                       std::to_string(cells.size()) + ")");
    }
    double v[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (size_t k = 0; k < cells.size(); ++k) {
      const std::string s = trimmed(cells[k]);
      char* end = nullptr;
      errno = 0;
      v[k] = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v[k])) {
        throw InputError(where(k) + kColumns[k] + ": must be a finite number (got '" + s + "')");
      }
    }
    MasterSample m;
    m.t = v[0];
    if (!samples.empty() && !(m.t > samples.back().t)) {
      throw InputError(where(0) + "t: times must increase strictly (got " + fmt(m.t) + " after " +
                       fmt(samples.back().t) + ")");
    }
    m.X.p = Vec3(v[1], v[2], v[3]);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (!(std::abs(q.norm() - 1.0) <= kQuaternionTolerance)) {
      throw InputError(where(4) + "qx..qw: the quaternion must have unit norm (got " +
                       fmt(q.norm()) + ")");
    }
    m.X.R = q.normalized().toRotationMatrix();
    if (cells.size() == 9) {
      if (v[8] != 0.0 && v[8] != 1.0)
        throw InputError(where(8) + "clutch: must be 0 or 1 (got " + fmt(v[8]) + ")");
      m.clutch = v[8] == 1.0;
    }
    samples.push_back(m);
  }
  return samples;
}

namespace {

constexpr int kMaxExtendsDepth = 8;

/// A parsed scenario with its bases merged under it, and which file each field came from.
struct ScenarioTree {
  YAML::Node root;
  std::vector<model::yaml::Origin> origins;  // empty: every field is the file's own
};

ScenarioTree scenario_root(const std::string& yaml_text, const std::string& source, const std::string& base_dir,
                           bool may_be_empty, std::vector<std::string>& chain);
Scenario scenario_from_root(ScenarioTree tree, const std::string& source, const std::string& base_dir,
                            const std::vector<std::string>& overrides);

/// A scenario file's text; InputError naming the file when it cannot be read.
std::string read_scenario_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the scenario file (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the scenario file (read error)");
  return text.str();
}

/// The folder relative paths of a scenario file start from.
std::string folder_of(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

/// What a scenario's source is compared by on an extends chain: the built-in's name, else the
/// file's normalised path.
std::string chain_key(const std::string& source) {
  if (source.rfind("builtin:", 0) == 0) return source;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::path(source), ec);
  return ec ? source : p.string();
}

/// The base's tree with the child's over it: mappings merge key by key, anything else (a value,
/// a list) the child's replaces, and so does a mapping whose `type` differs from the base's (a
/// waypoint trajectory over a quintic one keeps none of the quintic's keys). At the top, name and
/// description are the child's alone (they name the file) and extends is consumed.
/// The nodes are shared, not copied, so that they keep their lines for the errors; `origins`
/// learns that every field the child replaces (at `path`, below) is the child's (`source`).
void merge_into(YAML::Node base, const YAML::Node& child, bool top, const std::string& path, const std::string& source,
                std::vector<model::yaml::Origin>& origins) {
  if (top) {
    base.remove("name");
    base.remove("description");
    base.remove("extends");
  }
  for (const auto& kv : child) {
    const std::string key = kv.first.Scalar();
    if (top && key == "extends") continue;
    const std::string at = child_path(path, key);
    const YAML::Node& lookup = base;  // the const [] does not insert
    YAML::Node b = lookup[key];       // refers into base
    const bool maps = b.IsDefined() && b.IsMap() && kv.second.IsMap();
    const YAML::Node bt = maps ? lookup[key]["type"] : YAML::Node();
    const YAML::Node ct = maps ? kv.second["type"] : YAML::Node();
    const bool retyped = bt.IsDefined() && ct.IsDefined() && !(bt.IsScalar() && ct.IsScalar() && bt.Scalar() == ct.Scalar());
    if (maps && !retyped) {
      merge_into(b, kv.second, false, at, source, origins);
    } else {
      base[key] = kv.second;
      std::erase_if(origins, [&](const model::yaml::Origin& o) { return model::yaml::covers(at, o.path); });
      origins.push_back({at, source});
    }
  }
}

/// A unit key's value as written, or its default.
std::string unit_of(const YAML::Node& root, const char* key, const char* fallback) {
  const YAML::Node n = root[key];
  return n.IsDefined() && n.IsScalar() ? n.Scalar() : std::string(fallback);
}

/// `root` with the scenario it extends (a built-in name, or a file relative to base_dir) merged
/// under it, recursively; chain holds the sources on the way (cycles are errors). The base must
/// be a valid scenario on its own (it is loaded alone first, so its errors name its file), and
/// both must read numbers in the same units.
ScenarioTree with_base(const YAML::Node& root, const std::string& source, const std::string& base_dir,
                       std::vector<std::string>& chain) {
  const YAML::Node ext = root["extends"];
  if (!ext.IsDefined()) return {root, {}};
  const std::string where = source + ":" + std::to_string(line_of(ext, 1)) + ": extends: ";
  if (!ext.IsScalar() || ext.Scalar().empty()) {
    throw InputError(where + "must name a built-in scenario or a scenario file (got " + describe(ext) + ")");
  }
  const std::string name = ext.Scalar();
  std::string text, base_source, dir;
  const auto& table = builtin_table();
  if (const auto it = table.find(name); it != table.end()) {
    text = it->second;
    base_source = "builtin:" + name;
  } else {
    const fs::path path = base_dir.empty() ? fs::path() : (fs::path(base_dir) / name).lexically_normal();
    std::error_code ec;
    if (base_dir.empty() || !fs::is_regular_file(path, ec)) {
      throw InputError(where + "'" + name + "' is neither a built-in scenario (" + join(builtin_names()) +
                       ")" + (base_dir.empty() ? "" : " nor a file relative to " + base_dir));
    }
    base_source = path.string();
    text = read_scenario_text(base_source);
    dir = folder_of(base_source);
  }
  const std::string key = chain_key(base_source);
  if (std::find(chain.begin(), chain.end(), key) != chain.end() || static_cast<int>(chain.size()) >= kMaxExtendsDepth) {
    chain.push_back(key);
    throw InputError(where + "'" + name + "' leads back to itself or is more than " + std::to_string(kMaxExtendsDepth) +
                     " deep (" + join(chain, " -> ") + ")");
  }
  chain.push_back(key);
  ScenarioTree tree = scenario_root(text, base_source, dir, false, chain);
  try {
    scenario_from_root(tree, base_source, dir, {});  // the base alone: its own errors, in its own file
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (checking '" + name + "', the base of " + source + ":" +
                     std::to_string(line_of(ext, 1)) + ")");
  }
  const YAML::Node& base = tree.root;
  for (const auto& [key, fallback] : {std::pair<const char*, const char*>{"units", "m"}, {"angles", "rad"}}) {
    const std::string mine = unit_of(root, key, fallback), theirs = unit_of(base, key, fallback);
    if (mine != theirs) {
      throw InputError(where + "'" + name + "' reads its numbers in " + key + ": " + theirs + ", this file in " +
                       mine + (root[key].IsDefined() ? "" : " (the default)") + ": give the same " + key);
    }
  }
  // The whole tree is the base's (or its bases', which come later in the list) but for what this
  // file writes.
  tree.origins.insert(tree.origins.begin(), model::yaml::Origin{"", base_source});
  merge_into(tree.root, root, true, "", source, tree.origins);
  return tree;
}

/// The parsed scenario with its bases merged under it (extends), before overrides.
ScenarioTree scenario_root(const std::string& yaml_text, const std::string& source, const std::string& base_dir,
                           bool may_be_empty, std::vector<std::string>& chain) {
  YAML::Node root = model::yaml::parse(yaml_text, source);
  if ((!root.IsDefined() || root.IsNull()) && !may_be_empty) {
    throw InputError(
        source +
        ":1: empty scenario (expected a mapping of scenario fields, see docs/scenarios.md)");
  }
  if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
    throw InputError(source + ":" + std::to_string(line_of(root, 1)) +
                     ": a scenario must be a mapping of fields (got " + describe(root) + ")");
  }
  if (root.IsMap() && static_cast<const YAML::Node&>(root)["extends"].IsDefined()) {
    if (chain.empty()) chain.push_back(chain_key(source));
    return with_base(root, source, base_dir, chain);
  }
  return {root, {}};
}

/// The scenario of a parsed (and merged) tree, with the overrides applied to it.
Scenario scenario_from_root(ScenarioTree tree, const std::string& source, const std::string& base_dir,
                            const std::vector<std::string>& overrides) {
  YAML::Node& root = tree.root;
  Context c;
  c.source = source;
  c.base_dir = base_dir;
  c.origins = std::move(tree.origins);
  for (const std::string& o : overrides)
    c.overrides.emplace_back(apply_override(root, o, source), o);

  const MapReader top(c, Field{root, "", line_of(root, 1)}, allowed_keys(""));
  if (const auto u = top.optional("units")) {
    if (read_choice(c, *u, "length unit", {"m", "mm"}) == "mm") c.length_divisor = 1000.0;
  }
  if (const auto a = top.optional("angles")) {
    if (read_choice(c, *a, "angle unit", {"rad", "deg"}) == "deg") c.degrees = true;
  }

  Scenario s;
  s.source = source;
  s.name = fs::path(source).stem().string();
  if (source.rfind("builtin:", 0) == 0) s.name = source.substr(8);
  if (const auto x = top.optional("name")) s.name = read_string(c, *x);
  if (s.name.empty()) fail(c, *top.optional("name"), "must not be empty");
  if (const auto x = top.optional("description")) s.description = read_string(c, *x);
  const model::Robot robot = [&] {
    if (const auto x = top.optional("robot")) return read_robot(c, *x, s.robot);
    return model::builtin_robot(s.robot);
  }();
  if (const auto x = top.optional("duration")) s.duration = read_si(c, *x, Sign::kPositive);
  if (const auto x = top.optional("seed")) s.seed = read_seed(c, *x);
  if (const auto x = top.optional("rates")) {
    read_rates(c, *x, s.rates);
  } else {
    read_rates(c, Field{YAML::Node(YAML::NodeType::Map), "rates", 1}, s.rates);
  }
  if (const auto x = top.optional("environment")) read_environment(c, *x, s.obstacles);
  if (const auto x = top.optional("plant")) read_plant(c, *x, s.plant);
  if (const auto x = top.optional("controller")) read_controller(c, *x, s.controller);
  if (const auto x = top.optional("trajectory")) {
    read_trajectory(c, *x, robot, s.trajectory);
  } else {
    s.trajectory.from = robot.psi_home();
  }
  if (const auto x = top.optional("master")) read_master(c, *x, s.master);
  if (const auto x = top.optional("sensing")) {
    const auto ctrl = top.optional("controller");
    const YAML::Node ctrl_node = ctrl ? ctrl->node : YAML::Node();
    const bool reaction_given = ctrl_node.IsMap() && ctrl_node["reaction"].IsDefined();
    read_sensing(c, *x, robot, s.sensing, s.controller, reaction_given);
  }
  if (s.controller.type == "hybrid") {
    const auto x = top.optional("controller");
    if (!(s.plant.probe_radius > 0.0)) {
      fail(c, *x, "type hybrid needs plant.probe_radius > 0 (the probe sphere that presses the surface)");
    }
    if (s.controller.hybrid.source == "tip_sensor" && !s.plant.tip_force_sensor) {
      fail(c, *x, "hybrid.source.type tip_sensor needs plant.tip_force_sensor: true");
    }
    if (s.controller.reaction != "none") {
      // The hybrid controller presses the surface on purpose and owns its commands (engage,
      // retract, hold); a collision reaction that silently did nothing would be a surprise. The
      // error points at the reaction where it was given: controller.reaction or
      // sensing.collision.reaction.
      // (Both maps were read above, so their keys are valid.)
      std::optional<Field> where = MapReader(c, *x, allowed_keys("controller")).optional("reaction");
      if (!where) {
        if (const auto sensing = top.optional("sensing")) {
          if (const auto col = MapReader(c, *sensing, allowed_keys("sensing")).optional("collision")) {
            where = MapReader(c, *col, allowed_keys("sensing.collision")).optional("reaction");
          }
        }
      }
      fail(c, where ? *where : *x, "controller type hybrid does not apply a collision reaction ('" + s.controller.reaction +
                         "'): use reaction: none (the collision detector still runs and reports)");
    }
  }
  if (s.controller.type == "teleop" && s.master.type == "none") {
    const auto x = top.optional("controller");
    fail(c, *x, "type teleop needs a master (master.type csv or targets)");
  }
  if (const auto x = top.optional("metrics")) {
    for (const Field& item : read_list(c, *x, "a list of metric names")) {
      const std::string name = read_string(c, item);
      if (name.empty()) fail(c, item, "must not be empty");
      s.metrics.push_back(name);
    }
  }
  if (const auto x = top.optional("checks")) read_checks(c, *x, s.checks);
  s.text = scenario_to_yaml(s);
  return s;
}

}  // namespace

Scenario load_scenario_yaml(const std::string& yaml_text, const std::string& source,
                            const std::string& base_dir,
                            const std::vector<std::string>& overrides) {
  std::vector<std::string> chain;
  return scenario_from_root(scenario_root(yaml_text, source, base_dir, !overrides.empty(), chain), source, base_dir,
                            overrides);
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  return load_scenario_yaml(read_scenario_text(path), path, folder_of(path), overrides);
}

std::vector<std::pair<std::string, std::string>> builtin_scenarios() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [name, text] : builtin_table()) {
    std::string description;
    try {
      const YAML::Node root = YAML::Load(text);
      if (root.IsMap() && root["description"] && root["description"].IsScalar()) {
        description = root["description"].Scalar();
      }
    } catch (const YAML::Exception&) {
      // A broken built-in file fails its own load; the list still shows its name.
    }
    out.emplace_back(name, description);
  }
  return out;
}

Scenario resolve_scenario(const std::string& name_or_path,
                          const std::vector<std::string>& overrides) {
  const auto& table = builtin_table();
  const auto it = table.find(name_or_path);
  if (it != table.end())
    return load_scenario_yaml(it->second, "builtin:" + name_or_path, "", overrides);
  std::error_code ec;
  if (!fs::is_regular_file(name_or_path, ec)) {
    throw InputError("scenario '" + name_or_path + "' is neither a built-in scenario (" +
                     join(builtin_names()) + ") nor a file");
  }
  return load_scenario_file(name_or_path, overrides);
}

const char* default_scenario_name() { return "default"; }

std::string scenario_to_yaml(const Scenario& s) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  kv(e, "name", s.name);
  if (!s.description.empty()) kv(e, "description", s.description);
  kv(e, "robot", s.robot);
  kn(e, "duration", s.duration);
  kv(e, "seed", std::to_string(s.seed));
  kv(e, "units", "m");
  kv(e, "angles", "rad");

  e << YAML::Key << "rates" << YAML::Value << YAML::BeginMap;
  kn(e, "joint", s.rates.joint);
  kn(e, "config", s.rates.config);
  kn(e, "tracker", s.rates.tracker);
  kn(e, "force", s.rates.force);
  kn(e, "master", s.rates.master);
  kn(e, "record", s.rates.record);
  kn(e, "replay", s.rates.replay);
  e << YAML::EndMap;

  e << YAML::Key << "environment" << YAML::Value << YAML::BeginMap << YAML::Key << "obstacles"
    << YAML::Value;
  e << YAML::BeginSeq;
  for (const ObstacleSpec& o : s.obstacles) {
    e << YAML::BeginMap;
    kv(e, "type", o.type);
    kv(e, "name", o.name);
    if (o.type != "curved_tube" || !o.center.isZero()) {
      e << YAML::Key << "center" << YAML::Value;
      emit_vec3(e, o.center);
    }
    if (o.type != "sphere" && o.type != "curved_tube" && o.type != "block" && o.type != "diamond_block") {
      e << YAML::Key << "axis" << YAML::Value;
      emit_vec3(e, o.axis);
    }
    const bool block = o.type == "block" || o.type == "diamond_block";
    if (o.type != "plane" && !block) kn(e, "radius", o.radius);
    if (block) {
      e << YAML::Key << "rpy" << YAML::Value;
      emit_vec3(e, o.rpy);
      e << YAML::Key << "size" << YAML::Value;
      emit_vec3(e, o.size);
    }
    if (o.type == "diamond_block") {
      e << YAML::Key << "diamond" << YAML::Value << YAML::BeginMap;
      kn(e, "diagonal_x", o.diamond_diagonals.x());
      kn(e, "diagonal_y", o.diamond_diagonals.y());
      kn(e, "height", o.diamond_height);
      kn(e, "top", o.diamond_top);
      e << YAML::EndMap;
    }
    if (block && o.inclusion_stiffness > 0.0) {
      e << YAML::Key << "inclusion" << YAML::Value << YAML::BeginMap;
      kn(e, "stiffness", o.inclusion_stiffness);
      e << YAML::Key << "point" << YAML::Value;
      emit_vec3(e, o.inclusion_point);
      e << YAML::Key << "axis" << YAML::Value;
      emit_vec3(e, o.inclusion_axis);
      kn(e, "width", o.inclusion_width);
      e << YAML::EndMap;
    }
    kv(e, "law", o.law);
    kn(e, "exponent", o.exponent);
    if (o.type == "cylinder" || o.type == "straight_tube") kn(e, "length", o.length);
    if (o.type == "curved_tube") {
      kn(e, "bend_radius", o.bend_radius);
      kn(e, "bend_angle", o.bend_angle);
      e << YAML::Key << "rpy" << YAML::Value;
      emit_vec3(e, o.rpy);
    }
    kn(e, "stiffness", o.stiffness);
    kn(e, "mu", o.mu);
    kn(e, "appear", o.appear);
    kn(e, "disappear", o.disappear);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;

  const PlantSpec& p = s.plant;
  e << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  kv(e, "ideal", p.ideal);
  kv(e, "gravity", p.gravity);
  if (p.mu) kn(e, "mu", *p.mu);
  if (p.backlash) kn(e, "backlash", *p.backlash);
  e << YAML::Key << "servo" << YAML::Value << YAML::BeginMap;
  kn(e, "kp", p.servo_kp);
  kn(e, "kd", p.servo_kd);
  kn(e, "velocity_limit", p.servo_velocity_limit);
  kn(e, "acceleration_limit", p.servo_acceleration_limit);
  e << YAML::EndMap;
  e << YAML::Key << "load_cells" << YAML::Value << YAML::BeginMap;
  kn(e, "noise", p.load_cell_noise);
  kn(e, "offset", p.load_cell_offset);
  e << YAML::EndMap;
  e << YAML::Key << "tracker" << YAML::Value << YAML::BeginMap;
  kv(e, "enabled", p.tracker.enabled);
  kn(e, "bias_position_rms", p.tracker.bias_position_rms);
  kn(e, "bias_angle_rms", p.tracker.bias_angle_rms);
  kn(e, "jitter_position_rms", p.tracker.jitter_position_rms);
  kn(e, "jitter_angle_rms", p.tracker.jitter_angle_rms);
  kn(e, "latency", p.tracker.latency);
  kn(e, "dropout_rate", p.tracker.dropout_rate);
  kv(e, "five_dof", p.tracker.five_dof);
  e << YAML::EndMap;
  kv(e, "tip_force_sensor", p.tip_force_sensor);
  kn(e, "probe_radius", p.probe_radius);
  e << YAML::Key << "tip_wrench" << YAML::Value << YAML::BeginMap << YAML::Key << "wrench"
    << YAML::Value;
  emit_vector(e, p.tip_wrench.data(), 6);
  kn(e, "start", p.tip_wrench_start);
  kn(e, "stop", p.tip_wrench_stop);
  e << YAML::EndMap << YAML::EndMap;

  const ControllerSpec& k = s.controller;
  e << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  kv(e, "type", k.type);
  e << YAML::Key << "csc" << YAML::Value << YAML::BeginMap;
  kn(e, "kp", k.csc_kp);
  kn(e, "kd", k.csc_kd);
  e << YAML::EndMap;
  kv(e, "compensation", k.compensation);
  e << YAML::Key << "teleop" << YAML::Value << YAML::BeginMap;
  kn(e, "v_max", k.v_max);
  kn(e, "v_min", k.v_min);
  kn(e, "eps_p", k.eps_p);
  kn(e, "lambda_p", k.lambda_p);
  kn(e, "omega_max", k.omega_max);
  kn(e, "omega_min", k.omega_min);
  kn(e, "eps_o", k.eps_o);
  kn(e, "lambda_o", k.lambda_o);
  kv(e, "task", k.task);
  kv(e, "joint_limit_weights", k.joint_limit_weights);
  kn(e, "q_dot_max", k.q_dot_max);
  e << YAML::EndMap;
  e << YAML::Key << "fixture" << YAML::Value << YAML::BeginMap;
  kv(e, "type", k.fixture);
  kn(e, "kd", k.fixture_kd);
  e << YAML::EndMap;
  kv(e, "reaction", k.reaction);
  if (k.type == "hybrid") {
    const HybridSpec& h = k.hybrid;
    e << YAML::Key << "hybrid" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "contact" << YAML::Value << YAML::BeginMap;
    kv(e, "type", h.contact);
    e << YAML::Key << "direction" << YAML::Value;
    emit_vec3(e, h.direction);
    if (h.contact == "line") {
      e << YAML::Key << "line" << YAML::Value;
      emit_vec3(e, h.line);
    }
    e << YAML::EndMap;
    e << YAML::Key << "force" << YAML::Value << YAML::BeginMap;
    kv(e, "unit", "N");
    kn(e, "settle_window", h.settle_window);
    e << YAML::Key << "setpoints" << YAML::Value << YAML::BeginSeq;
    for (const ForceSetpoint& p : h.force) {
      e << YAML::Flow << YAML::BeginMap;
      kn(e, "time", p.time);
      kn(e, "force", p.force);
      kn(e, "ramp", p.ramp);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq << YAML::EndMap;
    e << YAML::Key << "motion" << YAML::Value << YAML::BeginMap;
    kv(e, "type", h.motion);
    kn(e, "gain", h.motion_gain);
    if (h.motion == "raster") {
      kn(e, "speed", h.speed);
      kn(e, "transit_speed", h.transit_speed);
      kn(e, "settle_time", h.settle_time);
      e << YAML::Key << "raster" << YAML::Value << YAML::BeginMap;
      e << YAML::Key << "center" << YAML::Value;
      emit_vec3(e, h.raster_center);
      e << YAML::Key << "along" << YAML::Value;
      emit_vec3(e, h.raster_along);
      e << YAML::Key << "across" << YAML::Value;
      emit_vec3(e, h.raster_across);
      kn(e, "length", h.raster_length);
      kn(e, "width", h.raster_width);
      kn(e, "lines", h.raster_lines);
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
    e << YAML::Key << "gains" << YAML::Value << YAML::BeginMap;
    kn(e, "kp_force", h.kp_force);
    kn(e, "ki_force", h.ki_force);
    kn(e, "integral_limit", h.integral_limit);
    kn(e, "feed_forward_time_constant", h.feed_forward_time_constant);
    e << YAML::EndMap;
    e << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
    kv(e, "type", h.source);
    if (h.source == "intrinsic") {
      kv(e, "table", h.table);
      kv(e, "force_calibration", h.force_calibration);
      kv(e, "capstan_friction", h.capstan_friction);
      kn(e, "direction_band", h.direction_band);
      if (h.table == "scan") {
        e << YAML::Key << "scan" << YAML::Value << YAML::BeginMap;
        kn(e, "delta_min", h.scan_delta_min);
        kn(e, "delta_max", h.scan_delta_max);
        kn(e, "sweep_time", h.scan_sweep_time);
        e << YAML::EndMap;
      }
    }
    e << YAML::EndMap;
    e << YAML::Key << "engage" << YAML::Value << YAML::BeginMap;
    kv(e, "on", h.engage);
    if (h.engage == "contact") {
      kn(e, "threshold", h.engage_threshold);
      kn(e, "approach_speed", h.approach_speed);
      kn(e, "max_approach_time", h.max_approach_time);
    }
    kn(e, "disengage_time", h.disengage_time);
    e << YAML::EndMap;
    e << YAML::Key << "contact_loss" << YAML::Value << YAML::BeginMap;
    kv(e, "action", h.on_contact_loss);
    kn(e, "threshold", h.loss_threshold);
    kn(e, "time", h.loss_time);
    kn(e, "retract_distance", h.retract_distance);
    kn(e, "retract_speed", h.retract_speed);
    e << YAML::EndMap;
    e << YAML::EndMap;
  }
  e << YAML::EndMap;

  const CollisionSpec& cs = s.sensing.collision;
  e << YAML::Key << "sensing" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "collision" << YAML::Value << YAML::BeginMap;
  kv(e, "enabled", cs.enabled);
  kv(e, "detectors", cs.detectors);
  kv(e, "threshold", cs.threshold);
  kv(e, "window_q", cs.window_q);
  kv(e, "filter_window", cs.filter_window);
  kn(e, "epsilon", cs.epsilon);
  kn(e, "epsilon_floor", cs.epsilon_floor);
  kn(e, "epsilon_gain", cs.epsilon_gain);
  kn(e, "zeta", cs.zeta);
  kn(e, "zeta_alpha", cs.zeta_alpha);
  kn(e, "gate_wait_s", cs.gate_wait_s);
  kn(e, "baseline_time", cs.baseline_time);
  kn(e, "baseline_cusum_weight", cs.baseline_cusum_weight);
  kv(e, "locate", cs.locate);
  if (cs.contact_models.empty()) {
    kv(e, "contact_model", cs.contact_model);
  } else {
    e << YAML::Key << "contact_model" << YAML::Value << YAML::Flow << cs.contact_models;
  }
  kv(e, "contact_exclude_free", cs.contact_exclude_free);
  kv(e, "locate_with_load_cells", cs.locate_with_load_cells);
  kv(e, "identify_with_load_cells", cs.identify_with_load_cells);
  kv(e, "stop_affected", cs.stop_affected);
  kn(e, "rearm_s", cs.rearm_s);
  kn(e, "cusum_drift", cs.cusum_drift);
  kn(e, "cusum_limit", cs.cusum_limit);
  kn(e, "distal_explains_s", cs.distal_explains_s);
  kn(e, "onset_explains_s", cs.onset_explains_s);
  kn(e, "proximal_onset_keeps_s", cs.proximal_onset_keeps_s);
  kv(e, "locate_from_onset", cs.locate_from_onset);
  kn(e, "contact_onset_search_s", cs.contact_onset_search_s);
  kn(e, "contact_onset_search_after_s", cs.contact_onset_search_after_s);
  kn(e, "jfd_onset_fraction", cs.jfd_onset_fraction);
  kv(e, "jfd_onset_extrapolate", cs.jfd_onset_extrapolate);
  e << YAML::Key << "jfd" << YAML::Value << YAML::BeginMap;
  kv(e, "model", cs.jfd_model);
  kn(e, "xi_floor", cs.jfd_xi_floor);
  kn(e, "friction_fraction", cs.jfd_friction_fraction);
  kn(e, "residual_fraction", cs.jfd_residual_fraction);
  kn(e, "load_cell_noise", cs.jfd_load_cell_noise);
  kn(e, "alpha", cs.jfd_alpha);
  kv(e, "window_q", cs.jfd_window_q);
  e << YAML::EndMap;
  e << YAML::Key << "displacement" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "segments" << YAML::Value << YAML::Flow << cs.displacement_segments;
  kn(e, "threshold", cs.displacement_threshold);
  kn(e, "window_s", cs.displacement_window_s);
  kv(e, "average", cs.displacement_average);
  kn(e, "max_travel", cs.displacement_max_travel);
  kv(e, "window_q", cs.displacement_window_q);
  e << YAML::EndMap << YAML::EndMap << YAML::EndMap;

  const TrajectorySpec& t = s.trajectory;
  e << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  kv(e, "type", t.type);
  e << YAML::Key << "from" << YAML::Value;
  emit_vec(e, t.from);
  if (t.type == "quintic") {
    e << YAML::Key << "to" << YAML::Value;
    emit_vec(e, t.to);
  }
  if (t.type == "waypoints") {
    e << YAML::Key << "waypoints" << YAML::Value << YAML::BeginSeq;
    for (const VecX& w : t.waypoints) emit_vec(e, w);
    e << YAML::EndSeq;
  }
  kn(e, "start", t.start);
  if (t.type != "hold") kn(e, "duration", t.duration);
  if (t.type == "sinusoid") {
    kv(e, "coordinate", t.coordinate);
    kn(e, "amplitude", t.amplitude);
    kn(e, "frequency", t.frequency);
  }
  e << YAML::EndMap;

  const MasterSpec& m = s.master;
  e << YAML::Key << "master" << YAML::Value << YAML::BeginMap;
  kv(e, "type", m.type);
  if (m.type == "csv") kv(e, "file", m.file);
  if (m.type == "targets") {
    e << YAML::Key << "targets" << YAML::Value << YAML::BeginSeq;
    for (const Pose& X : m.targets) {
      e << YAML::BeginMap << YAML::Key << "position" << YAML::Value;
      emit_vec3(e, X.p);
      e << YAML::Key << "rotation" << YAML::Value;
      emit_matrix(e, X.R);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
    kn(e, "hold", m.hold);
  }
  kn(e, "scale", m.scale);
  e << YAML::Key << "R_0mb" << YAML::Value;
  emit_matrix(e, m.R_0mb);
  e << YAML::Key << "R_t" << YAML::Value;
  emit_matrix(e, m.R_t);
  kv(e, "rotation_frame", m.rotation_frame);
  kv(e, "fixed_orientation", m.fixed_orientation);
  e << YAML::EndMap;

  e << YAML::Key << "metrics" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const std::string& name : s.metrics) e << name;
  e << YAML::EndSeq;
  e << YAML::Key << "checks" << YAML::Value;
  if (s.checks.empty()) e << YAML::Flow;
  e << YAML::BeginSeq;
  for (const CheckSpec& ch : s.checks) {
    e << YAML::BeginMap;
    kv(e, "name", ch.name);
    kv(e, "metric", ch.metric);
    kv(e, "op", ch.op);
    kn(e, "limit", ch.limit);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace tendril::app
