#include "tendril/statics/uncertainty_table.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"

namespace tendril::statics {

MotionDirection motion_direction(double theta_dot) {
  return theta_dot < 0.0 ? MotionDirection::kBending : MotionDirection::kStraightening;
}

const char* motion_direction_name(MotionDirection d) {
  return d == MotionDirection::kBending ? "bending" : "straightening";
}

bool UncertaintyGrid::is_valid(std::string* why) const {
  auto bad = [why](const char* what) {
    if (why != nullptr) *why = what;
    return false;
  };
  if (!std::isfinite(theta_min) || !std::isfinite(theta_max) || !(theta_min < theta_max)) {
    return bad("theta: min must be below max, both finite");
  }
  if (!std::isfinite(delta_min) || !std::isfinite(delta_max) || !(delta_min < delta_max)) {
    return bad("delta: min must be below max, both finite");
  }
  if (theta_cells < 1 || theta_cells > 10000) return bad("theta.cells: must be in [1, 10000]");
  if (delta_cells < 1 || delta_cells > 10000) return bad("delta.cells: must be in [1, 10000]");
  return true;
}

UncertaintyTable::UncertaintyTable(const UncertaintyGrid& grid, int num_values, std::string segment)
    : grid_(grid), num_values_(num_values), segment_(std::move(segment)) {
  std::string why;
  if (!grid_.is_valid(&why)) throw InputError("uncertainty table grid: " + why);
  if (num_values_ < 1 || num_values_ > 64) {
    throw InputError("uncertainty table: values_per_node must be in [1, 64] (got " +
                     std::to_string(num_values_) + ")");
  }
  const size_t nodes = static_cast<size_t>(grid_.theta_nodes()) * static_cast<size_t>(grid_.delta_nodes());
  values_.assign(2 * nodes * static_cast<size_t>(num_values_), 0.0);
  sum_.assign(values_.size(), 0.0);
  weight_.assign(2 * nodes, 0.0);
  sampled_.assign(2 * nodes, 0.0);
}

size_t UncertaintyTable::index(MotionDirection d, int i, int j) const {
  const size_t nodes = static_cast<size_t>(grid_.theta_nodes()) * static_cast<size_t>(grid_.delta_nodes());
  return static_cast<size_t>(d) * nodes + static_cast<size_t>(i) * static_cast<size_t>(grid_.delta_nodes()) +
         static_cast<size_t>(j);
}

Eigen::Map<const VecX> UncertaintyTable::node(MotionDirection d, int i, int j) const {
  assert(i >= 0 && i < grid_.theta_nodes() && j >= 0 && j < grid_.delta_nodes());
  return Eigen::Map<const VecX>(values_.data() + index(d, i, j) * static_cast<size_t>(num_values_),
                                num_values_);
}

double UncertaintyTable::node_weight(MotionDirection d, int i, int j) const {
  assert(i >= 0 && i < grid_.theta_nodes() && j >= 0 && j < grid_.delta_nodes());
  return sampled_[index(d, i, j)];
}

void UncertaintyTable::set_node(MotionDirection d, int i, int j, const Eigen::Ref<const VecX>& values) {
  if (i < 0 || i >= grid_.theta_nodes() || j < 0 || j >= grid_.delta_nodes()) {
    throw InputError("uncertainty table: node (" + std::to_string(i) + ", " + std::to_string(j) +
                     ") is outside the " + std::to_string(grid_.theta_nodes()) + " x " +
                     std::to_string(grid_.delta_nodes()) + " grid");
  }
  if (values.size() != num_values_) {
    throw InputError("uncertainty table: a node holds " + std::to_string(num_values_) +
                     " values, got " + std::to_string(values.size()));
  }
  double* p = values_.data() + index(d, i, j) * static_cast<size_t>(num_values_);
  for (int k = 0; k < num_values_; ++k) p[k] = values[k];
}

namespace {

// Cell index and fraction of x on a grid of `cells` cells over [lo, hi], clamped.
void locate(double x, double lo, double hi, int cells, int& cell, double& frac) {
  const double t = std::clamp((x - lo) / (hi - lo), 0.0, 1.0) * cells;
  cell = std::min(static_cast<int>(std::floor(t)), cells - 1);
  frac = t - cell;
}

}  // namespace

void UncertaintyTable::lookup(MotionDirection d, double theta, double delta, Eigen::Ref<VecX> out) const {
  assert(out.size() == num_values_);
  int i = 0, j = 0;
  double u = 0.0, v = 0.0;
  locate(theta, grid_.theta_min, grid_.theta_max, grid_.theta_cells, i, u);
  locate(delta, grid_.delta_min, grid_.delta_max, grid_.delta_cells, j, v);
  const size_t n = static_cast<size_t>(num_values_);
  const double* p00 = values_.data() + index(d, i, j) * n;
  const double* p01 = values_.data() + index(d, i, j + 1) * n;
  const double* p10 = values_.data() + index(d, i + 1, j) * n;
  const double* p11 = values_.data() + index(d, i + 1, j + 1) * n;
  const double w00 = (1.0 - u) * (1.0 - v), w01 = (1.0 - u) * v, w10 = u * (1.0 - v), w11 = u * v;
  for (size_t k = 0; k < n; ++k) {
    out[static_cast<Eigen::Index>(k)] = w00 * p00[k] + w01 * p01[k] + w10 * p10[k] + w11 * p11[k];
  }
}

void UncertaintyTable::add_sample(MotionDirection d, double theta, double delta,
                                  const Eigen::Ref<const VecX>& deviation) {
  if (deviation.size() != num_values_) {
    throw InputError("uncertainty table sample: expected " + std::to_string(num_values_) +
                     " deviations, got " + std::to_string(deviation.size()));
  }
  if (!std::isfinite(theta) || !std::isfinite(delta) || !deviation.allFinite()) {
    throw InputError("uncertainty table sample: theta, delta and deviations must be finite");
  }
  int i = 0, j = 0;
  double u = 0.0, v = 0.0;
  locate(theta, grid_.theta_min, grid_.theta_max, grid_.theta_cells, i, u);
  locate(delta, grid_.delta_min, grid_.delta_max, grid_.delta_cells, j, v);
  const int di[4] = {0, 0, 1, 1}, dj[4] = {0, 1, 0, 1};
  const double w[4] = {(1.0 - u) * (1.0 - v), (1.0 - u) * v, u * (1.0 - v), u * v};
  for (int c = 0; c < 4; ++c) {
    if (w[c] == 0.0) continue;
    const size_t idx = index(d, i + di[c], j + dj[c]);
    weight_[idx] += w[c];
    for (int k = 0; k < num_values_; ++k) sum_[idx * static_cast<size_t>(num_values_) + static_cast<size_t>(k)] += w[c] * deviation[k];
  }
}

int UncertaintyTable::finish_samples() {
  int empty = 0;
  const size_t n = static_cast<size_t>(num_values_);
  for (size_t idx = 0; idx < weight_.size(); ++idx) {
    if (weight_[idx] > 0.0) {
      for (size_t k = 0; k < n; ++k) values_[idx * n + k] = sum_[idx * n + k] / weight_[idx];
    } else {
      ++empty;
    }
  }
  for (size_t idx = 0; idx < weight_.size(); ++idx) sampled_[idx] += weight_[idx];
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(weight_.begin(), weight_.end(), 0.0);
  return empty;
}

std::string UncertaintyTable::to_json() const {
  nlohmann::json j;
  j["format"] = "tendril.uncertainty_table";
  j["version"] = 1;
  j["segment"] = segment_;
  j["units"] = "N";
  j["theta"] = {{"min", grid_.theta_min}, {"max", grid_.theta_max}, {"cells", grid_.theta_cells}};
  j["delta"] = {{"min", grid_.delta_min}, {"max", grid_.delta_max}, {"cells", grid_.delta_cells}};
  j["values_per_node"] = num_values_;
  for (MotionDirection d : {MotionDirection::kBending, MotionDirection::kStraightening}) {
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < grid_.theta_nodes(); ++i) {
      nlohmann::json row = nlohmann::json::array();
      for (int jj = 0; jj < grid_.delta_nodes(); ++jj) {
        const Eigen::Map<const VecX> v = node(d, i, jj);
        row.push_back(std::vector<double>(v.data(), v.data() + v.size()));
      }
      rows.push_back(std::move(row));
    }
    j["tables"][motion_direction_name(d)] = std::move(rows);
  }
  // 17 significant digits round-trip a double.
  return j.dump() + "\n";
}

void UncertaintyTable::save(const std::string& path) const {
  const std::string text = to_json();
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(path + ": cannot write the uncertainty table (cannot create " + tmp + ")");
    f << text;
    f.flush();
    if (!f) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(path + ": cannot write the uncertainty table (write failed)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError(path + ": cannot write the uncertainty table (" + ec.message() + ")");
  }
}

UncertaintyTable UncertaintyTable::load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot read the uncertainty table file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse(ss.str(), path);
}

namespace {

[[noreturn]] void bad(const std::string& source, const std::string& field, const std::string& what) {
  throw InputError(source + ": " + field + ": " + what);
}

const nlohmann::json& field(const nlohmann::json& j, const std::string& source, const char* key,
                            const std::string& where) {
  if (!j.is_object() || !j.contains(key)) bad(source, where.empty() ? key : where + "." + key, "missing");
  return j.at(key);
}

double number(const nlohmann::json& j, const std::string& source, const std::string& where) {
  if (!j.is_number()) bad(source, where, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(source, where, "must be finite");
  return v;
}

int integer(const nlohmann::json& j, const std::string& source, const std::string& where) {
  if (!j.is_number_integer()) bad(source, where, "must be an integer");
  return j.get<int>();
}

}  // namespace

UncertaintyTable UncertaintyTable::parse(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) bad(source, "(top level)", "must be an object");
  const auto& fmt = field(j, source, "format", "");
  if (!fmt.is_string() || fmt.get<std::string>() != "tendril.uncertainty_table") {
    bad(source, "format", "must be \"tendril.uncertainty_table\"");
  }
  if (integer(field(j, source, "version", ""), source, "version") != 1) {
    bad(source, "version", "unsupported (this build reads version 1)");
  }
  UncertaintyGrid g;
  const auto& th = field(j, source, "theta", "");
  g.theta_min = number(field(th, source, "min", "theta"), source, "theta.min");
  g.theta_max = number(field(th, source, "max", "theta"), source, "theta.max");
  g.theta_cells = integer(field(th, source, "cells", "theta"), source, "theta.cells");
  const auto& de = field(j, source, "delta", "");
  g.delta_min = number(field(de, source, "min", "delta"), source, "delta.min");
  g.delta_max = number(field(de, source, "max", "delta"), source, "delta.max");
  g.delta_cells = integer(field(de, source, "cells", "delta"), source, "delta.cells");
  std::string why;
  if (!g.is_valid(&why)) throw InputError(source + ": " + why);
  const int nv = integer(field(j, source, "values_per_node", ""), source, "values_per_node");
  if (nv < 1 || nv > 64) bad(source, "values_per_node", "must be in [1, 64]");
  std::string segment;
  if (j.contains("segment")) {
    if (!j["segment"].is_string()) bad(source, "segment", "must be a string");
    segment = j["segment"].get<std::string>();
  }
  UncertaintyTable t(g, nv, segment);
  const auto& tables = field(j, source, "tables", "");
  VecX v(nv);
  for (MotionDirection d : {MotionDirection::kBending, MotionDirection::kStraightening}) {
    const std::string name = std::string("tables.") + motion_direction_name(d);
    const auto& rows = field(tables, source, motion_direction_name(d), "tables");
    if (!rows.is_array() || static_cast<int>(rows.size()) != g.theta_nodes()) {
      bad(source, name, "must be an array of " + std::to_string(g.theta_nodes()) + " theta rows");
    }
    for (int i = 0; i < g.theta_nodes(); ++i) {
      const auto& row = rows[static_cast<size_t>(i)];
      const std::string rname = name + "[" + std::to_string(i) + "]";
      if (!row.is_array() || static_cast<int>(row.size()) != g.delta_nodes()) {
        bad(source, rname, "must be an array of " + std::to_string(g.delta_nodes()) + " delta nodes");
      }
      for (int jj = 0; jj < g.delta_nodes(); ++jj) {
        const auto& cell = row[static_cast<size_t>(jj)];
        const std::string cname = rname + "[" + std::to_string(jj) + "]";
        if (!cell.is_array() || static_cast<int>(cell.size()) != nv) {
          bad(source, cname, "must be an array of " + std::to_string(nv) + " numbers");
        }
        for (int k = 0; k < nv; ++k) v[k] = number(cell[static_cast<size_t>(k)], source, cname);
        t.set_node(d, i, jj, v);
      }
    }
  }
  return t;
}

namespace {

const model::Stage& table_stage(const model::Robot& robot, int stage, const UncertaintyTable& table) {
  if (stage < 0 || stage >= robot.num_stages() || robot.stage(stage).type != model::StageType::kSegment) {
    throw InputError("uncertainty table: stage " + std::to_string(stage) + " is not a continuum segment");
  }
  const model::Stage& st = robot.stage(stage);
  if (st.q_count != table.num_values()) {
    throw InputError("uncertainty table: segment '" + st.name + "' has " + std::to_string(st.q_count) +
                     " actuators but the table holds " + std::to_string(table.num_values()) +
                     " values per node");
  }
  return st;
}

}  // namespace

void add_robot_sample(const model::Robot& robot, int stage, UncertaintyTable& table,
                      const Eigen::Ref<const VecX>& psi, double theta_dot,
                      const Eigen::Ref<const VecX>& tau_deviation) {
  const model::Stage& st = table_stage(robot, stage, table);
  if (psi.size() != robot.num_psi() || tau_deviation.size() != robot.num_q()) {
    throw InputError("uncertainty table sample: psi and tau_deviation must have the robot's sizes");
  }
  table.add_sample(motion_direction(theta_dot), psi[st.psi_offset], psi[st.psi_offset + 1],
                   tau_deviation.segment(st.q_offset, st.q_count));
}

void lookup_robot(const model::Robot& robot, int stage, const UncertaintyTable& table,
                  const Eigen::Ref<const VecX>& psi, double theta_dot, Eigen::Ref<VecX> lambda) {
  const model::Stage& st = robot.stage(stage);
  assert(st.q_count == table.num_values() && lambda.size() == robot.num_q());
  table.lookup(motion_direction(theta_dot), psi[st.psi_offset], psi[st.psi_offset + 1],
               lambda.segment(st.q_offset, st.q_count));
}

double CapstanFriction::exponent(double theta) const {
  return c0 + c1 * std::abs(model::kTheta0 - theta);
}

CapstanFriction identify_capstan_friction(const model::Robot& robot, int stage, const UncertaintyTable& table,
                                          const Eigen::Ref<const VecX>& psi_base, double min_force,
                                          const UncertaintyTable* configuration) {
  const model::Stage& st = table_stage(robot, stage, table);
  if (psi_base.size() != 0 && psi_base.size() != robot.num_psi()) {
    throw InputError("capstan friction: psi_base must have " + std::to_string(robot.num_psi()) + " values");
  }
  if (!(min_force >= 0.0)) throw InputError("capstan friction: min_force must be >= 0");
  const UncertaintyGrid& g = table.grid();
  if (configuration != nullptr) {
    const UncertaintyGrid& c = configuration->grid();
    if (configuration->num_values() != 2 || c.theta_cells != g.theta_cells || c.delta_cells != g.delta_cells ||
        c.theta_min != g.theta_min || c.theta_max != g.theta_max || c.delta_min != g.delta_min ||
        c.delta_max != g.delta_max) {
      throw InputError("capstan friction: the configuration table must hold 2 values per node on the force table's grid");
    }
  }
  const MotionDirection B = MotionDirection::kBending, S = MotionDirection::kStraightening;
  // A loaded table carries no sample weights: every node counts as sampled.
  double total = 0.0;
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) total += table.node_weight(B, i, j) + table.node_weight(S, i, j);
  }
  auto both = [&](int i, int j) { return table.node_weight(B, i, j) > 0.0 && table.node_weight(S, i, j) > 0.0; };
  // The sweeps of the scan start at the ends of the theta range they cover: there the lines are
  // still crossing their stick band, not sliding. The first and last node sampled in both
  // directions of each delta column are left out.
  auto sampled = [&](int i, int j) {
    if (!both(i, j)) return false;
    bool below = false, above = false;
    for (int k = 0; k < i && !below; ++k) below = both(k, j);
    for (int k = i + 1; k < g.theta_nodes() && !above; ++k) above = both(k, j);
    return below && above;
  };
  StaticsWorkspace sws(robot);
  VecX psi = psi_base.size() ? VecX(psi_base) : robot.psi_home();
  const int it = st.psi_offset, id = it + 1;
  // One group per node and direction: the lines that qualify, their sensed force, the model force
  // at the configuration reached and the friction sign; the bend |Theta'| of that configuration.
  struct Group {
    double bend = 0.0;
    std::vector<double> sensed, model, sign;
  };
  std::vector<Group> groups;
  VecX tau_model[2];
  double bend[2] = {0.0, 0.0};
  int pairs = 0;
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      if (total > 0.0 && !sampled(i, j)) continue;
      psi[it] = table.node_theta(i);
      psi[id] = table.node_delta(j);
      const VecX tau_cmd = actuation_forces(robot, sws, psi, Vec6::Zero()).segment(st.q_offset, st.q_count);
      // dq/dtheta of the segment's lines at the node (the actuator drives a line when its force
      // does positive work on it: tau_i q_dot_i > 0; bending is theta_dot < 0).
      const VecX dq_dtheta = sws.J_joint_scaled.col(it).segment(st.q_offset, st.q_count);
      for (int d = 0; d < 2; ++d) {
        VecX p = psi;
        if (configuration != nullptr) {
          const auto lag = configuration->node(static_cast<MotionDirection>(d), i, j);
          p[it] = std::clamp(p[it] + lag[0], robot.psi_min()[it], robot.psi_max()[it]);
          p[id] += lag[1];
        }
        bend[d] = std::abs(model::kTheta0 - p[it]);
        tau_model[d] = actuation_forces(robot, sws, p, Vec6::Zero()).segment(st.q_offset, st.q_count);
      }
      Group grp[2];
      for (int k = 0; k < st.q_count; ++k) {
        const double tb = tau_cmd[k] + table.node(B, i, j)[k], ts = tau_cmd[k] + table.node(S, i, j)[k];
        if (!(ts * tb > 0.0) || !(std::abs(ts + tb) >= min_force)) continue;
        const double sb = -(tb + ts) * dq_dtheta[k] >= 0.0 ? 1.0 : -1.0;
        const double sensed[2] = {tb, ts}, sign[2] = {sb, -sb};
        for (int d = 0; d < 2; ++d) {
          grp[d].sensed.push_back(sensed[d]);
          grp[d].model.push_back(tau_model[d][k]);
          grp[d].sign.push_back(sign[d]);
        }
      }
      if (grp[0].sensed.size() < 2) continue;  // the internal load takes one line's worth
      pairs += static_cast<int>(grp[0].sensed.size());
      for (int d = 0; d < 2; ++d) {
        grp[d].bend = bend[d];
        groups.push_back(std::move(grp[d]));
      }
    }
  }
  if (pairs < 3) {
    throw InputError("capstan friction: segment '" + st.name + "': only " + std::to_string(pairs) +
                     " node-line pairs with both directions sampled and |tau| >= min_force (3 needed)");
  }
  // Residuals r_i = y_i - mean(y), y_i = e^{-s_i kappa} tau_i - tau_model,i (the internal load
  // p = mean(y) eliminated); dr_i/dkappa = y'_i - mean(y'), y'_i = -s_i e^{-s_i kappa} tau_i.
  auto accumulate = [&](const Vec2& c, Mat2* JtJ, Vec2* Jtr) {
    double se = 0.0;
    int n = 0;
    for (const Group& grp : groups) {
      const double kappa = c[0] + c[1] * grp.bend;
      const size_t m = grp.sensed.size();
      double ym = 0.0, dym = 0.0;
      for (size_t k = 0; k < m; ++k) {
        const double e = std::exp(-grp.sign[k] * kappa);
        ym += e * grp.sensed[k] - grp.model[k];
        dym += -grp.sign[k] * e * grp.sensed[k];
      }
      ym /= static_cast<double>(m);
      dym /= static_cast<double>(m);
      for (size_t k = 0; k < m; ++k) {
        const double e = std::exp(-grp.sign[k] * kappa);
        const double r = e * grp.sensed[k] - grp.model[k] - ym;
        const double dr = -grp.sign[k] * e * grp.sensed[k] - dym;
        se += r * r;
        ++n;
        if (JtJ != nullptr) {
          const Vec2 J(dr, dr * grp.bend);
          *JtJ += J * J.transpose();
          *Jtr -= J * r;
        }
      }
    }
    return std::sqrt(se / std::max(n, 1));
  };
  Vec2 c = Vec2::Zero();
  for (int iter = 0; iter < 30; ++iter) {
    Mat2 JtJ = Mat2::Zero();
    Vec2 Jtr = Vec2::Zero();
    accumulate(c, &JtJ, &Jtr);
    const Vec2 step = JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) break;
    c += step;
    if (step.norm() < 1e-13) break;
  }
  CapstanFriction out;
  out.identified = true;
  out.c0 = c[0];
  out.c1 = c[1];
  out.nodes = pairs;
  out.rms = accumulate(c, nullptr, nullptr);
  return out;
}

}  // namespace tendril::statics
