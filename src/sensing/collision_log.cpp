#include "tendril/sensing/collision_log.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <ostream>
#include <map>
#include <memory>
#include <sstream>

#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::sensing {

namespace {

constexpr const char* kPoseFields[7] = {"px", "py", "pz", "qw", "qx", "qy", "qz"};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

[[noreturn]] void fail(const std::string& source, long line, long column, const std::string& what) {
  std::string where = source + ":" + std::to_string(line);
  if (column > 0) where += ":" + std::to_string(column);
  throw InputError(where + ": " + what);
}

SeriesSummary summarize(std::vector<double>& v, const std::vector<double>& t) {
  SeriesSummary s;
  s.samples = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i == 0 || v[i] > s.max) {
      s.max = v[i];
      s.max_time = t[i];
    }
  }
  s.mean = sum / static_cast<double>(v.size());
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&sorted](double q) {
    const double pos = q * static_cast<double>(sorted.size() - 1);
    const auto i = static_cast<size_t>(pos);
    const double f = pos - static_cast<double>(i);
    return i + 1 < sorted.size() ? sorted[i] * (1.0 - f) + sorted[i + 1] * f : sorted[i];
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  return s;
}

}  // namespace

std::vector<std::string> collision_log_columns(const model::Robot& robot, bool forces,
                                               bool model_forces) {
  std::vector<std::string> cols{"time"};
  for (const std::string& n : robot.psi_names()) cols.push_back(n);
  for (const char* f : kPoseFields) cols.push_back(std::string("base.") + f);
  for (int s : robot.segment_stages()) {
    for (const char* f : kPoseFields) cols.push_back(robot.stage(s).name + ".end." + f);
  }
  if (forces) {
    for (const std::string& q : robot.q_names()) cols.push_back(q + ".force");
  }
  if (model_forces) {
    for (const std::string& q : robot.q_names()) cols.push_back(q + ".force_model");
  }
  return cols;
}

CollisionLog read_collision_log(const model::Robot& robot, std::istream& in,
                                const std::string& source) {
  CollisionLog log;
  log.source = source;
  const auto nseg = robot.segment_stages().size();
  const int n = robot.num_psi(), m = robot.num_q();
  // Column roles: 0 time, 1 psi, 2 base pose, 3 end pose, 4 force, 5 model force.
  std::map<std::string, std::pair<int, int>> known;  // name -> (role, index)
  known["time"] = {0, 0};
  for (int i = 0; i < n; ++i) known[robot.psi_names()[static_cast<size_t>(i)]] = {1, i};
  for (int f = 0; f < 7; ++f) known[std::string("base.") + kPoseFields[f]] = {2, f};
  for (size_t k = 0; k < nseg; ++k) {
    const std::string& name = robot.stage(robot.segment_stages()[k]).name;
    for (int f = 0; f < 7; ++f) {
      known[name + ".end." + kPoseFields[f]] = {3, static_cast<int>(k) * 7 + f};
    }
  }
  for (int a = 0; a < m; ++a) {
    known[robot.q_names()[static_cast<size_t>(a)] + ".force"] = {4, a};
    known[robot.q_names()[static_cast<size_t>(a)] + ".force_model"] = {5, a};
  }

  std::string line;
  long line_no = 0;
  std::vector<std::pair<int, int>> roles;  // per column
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    header = split(line);
    break;
  }
  if (header.empty()) fail(source, std::max(line_no, 1L), 0, "no header row (the log is empty)");
  const long header_line = line_no;
  std::map<std::string, int> seen;
  int forces = 0, model_forces = 0;
  for (size_t c = 0; c < header.size(); ++c) {
    const auto col = static_cast<long>(c + 1);
    const auto it = known.find(header[c]);
    if (it == known.end()) {
      fail(source, header_line, col,
           "unknown column '" + header[c] + "' (columns: docs/analyze.md; psi names of '" +
               robot.name() + "': " + robot.psi_names().front() + ", ...)");
    }
    if (seen.count(header[c]) != 0) fail(source, header_line, col, "column '" + header[c] + "' repeated");
    seen[header[c]] = static_cast<int>(c);
    roles.push_back(it->second);
    if (it->second.first == 4) ++forces;
    if (it->second.first == 5) ++model_forces;
  }
  for (const std::string& need : collision_log_columns(robot, false, false)) {
    if (seen.count(need) == 0) fail(source, header_line, 0, "missing column '" + need + "'");
  }
  if (forces != 0 && forces != m) {
    fail(source, header_line, 0, "load-cell columns must name every actuator (<q>.force), got " +
                                     std::to_string(forces) + " of " + std::to_string(m));
  }
  if (model_forces != 0 && (model_forces != m || forces == 0)) {
    fail(source, header_line, 0,
         "model-force columns need every actuator (<q>.force_model) and the load-cell columns");
  }
  log.has_forces = forces == m;
  log.has_model_forces = model_forces == m;

  std::vector<double> base(7), ends(7 * nseg);
  VecX psi(n), tau(m), tau_model(m);
  while (std::getline(in, line)) {
    ++line_no;
    const std::string tl = trim(line);
    if (tl.empty() || tl[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size()) {
      fail(source, line_no, static_cast<long>(std::min(cells.size(), header.size()) + 1),
           "expected " + std::to_string(header.size()) + " values, got " +
               std::to_string(cells.size()));
    }
    double time = 0.0;
    for (size_t c = 0; c < cells.size(); ++c) {
      const auto col = static_cast<long>(c + 1);
      const std::string& txt = cells[c];
      if (txt.empty()) fail(source, line_no, col, "column '" + header[c] + "': empty value");
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(txt.c_str(), &end);
      if (end != txt.c_str() + txt.size()) {
        fail(source, line_no, col, "column '" + header[c] + "': '" + txt + "' is not a number");
      }
      if (!std::isfinite(v)) {
        fail(source, line_no, col, "column '" + header[c] + "': '" + txt + "' is not finite");
      }
      const auto [role, idx] = roles[c];
      switch (role) {
        case 0: time = v; break;
        case 1: psi[idx] = v; break;
        case 2: base[static_cast<size_t>(idx)] = v; break;
        case 3: ends[static_cast<size_t>(idx)] = v; break;
        case 4: tau[idx] = v; break;
        case 5: tau_model[idx] = v; break;
        default: break;
      }
    }
    if (!log.t.empty() && !(time > log.t.back())) {
      fail(source, line_no, seen["time"] + 1,
           "time must increase (" + std::to_string(time) + " after " + std::to_string(log.t.back()) + ")");
    }
    auto to_pose = [&](const double* f, const std::string& which) {
      Eigen::Quaterniond q(f[3], f[4], f[5], f[6]);
      const double norm = q.norm();
      if (std::abs(norm - 1.0) > 0.01) {
        fail(source, line_no, seen[which + ".qw"] + 1,
             "quaternion " + which + ".q* has norm " + std::to_string(norm) + " (must be 1 within 0.01)");
      }
      q.normalize();
      Pose X;
      X.R = q.toRotationMatrix();
      X.p = Vec3(f[0], f[1], f[2]);
      return X;
    };
    log.t.push_back(time);
    log.psi.push_back(psi);
    log.base.push_back(to_pose(base.data(), "base"));
    std::vector<Pose> e(nseg);
    for (size_t k = 0; k < nseg; ++k) {
      e[k] = to_pose(ends.data() + 7 * k, robot.stage(robot.segment_stages()[k]).name + ".end");
    }
    log.end.push_back(std::move(e));
    if (log.has_forces) log.tau_lc.push_back(tau);
    if (log.has_model_forces) log.tau_model.push_back(tau_model);
  }
  if (log.t.size() < 3) fail(source, line_no, 0, "a log needs at least 3 samples");
  std::vector<double> dt;
  for (size_t i = 1; i < log.t.size(); ++i) dt.push_back(log.t[i] - log.t[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  log.rate_hz = 1.0 / dt[dt.size() / 2];
  return log;
}

void write_collision_log(const model::Robot& robot, const CollisionLog& log, std::ostream& out) {
  const std::vector<std::string> cols =
      collision_log_columns(robot, log.has_forces, log.has_forces && log.has_model_forces);
  for (size_t c = 0; c < cols.size(); ++c) out << (c == 0 ? "" : ",") << cols[c];
  out << '\n';
  char buf[32];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out << ',' << buf;
  };
  auto put_pose = [&](const Pose& X) {
    const Eigen::Quaterniond q(X.R);
    put(X.p.x());
    put(X.p.y());
    put(X.p.z());
    put(q.w());
    put(q.x());
    put(q.y());
    put(q.z());
  };
  for (size_t i = 0; i < log.t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", log.t[i]);
    out << buf;
    for (Eigen::Index j = 0; j < log.psi[i].size(); ++j) put(log.psi[i][j]);
    put_pose(log.base[i]);
    for (const Pose& X : log.end[i]) put_pose(X);
    if (log.has_forces) {
      for (Eigen::Index j = 0; j < log.tau_lc[i].size(); ++j) put(log.tau_lc[i][j]);
      if (log.has_model_forces) {
        for (Eigen::Index j = 0; j < log.tau_model[i].size(); ++j) put(log.tau_model[i][j]);
      }
    }
    out << '\n';
  }
}

CollisionLog read_collision_log_file(const model::Robot& robot, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the log file");
  return read_collision_log(robot, in, path);
}

CollisionAnalysis analyze_collision_log(const model::Robot& robot, const CollisionLog& log,
                                        CollisionOptions options) {
  options.smd.filter.rate_hz = log.rate_hz;
  options.force_location.rate_hz = log.rate_hz;  // the load cells come with every row
  CollisionDetector det(robot, options);
  const auto& segs = robot.segment_stages();
  const auto nseg = segs.size();
  kinematics::Workspace ws(robot);
  std::unique_ptr<statics::StaticsWorkspace> sws;
  if (log.has_forces && !log.has_model_forces) sws = std::make_unique<statics::StaticsWorkspace>(robot);

  std::vector<std::vector<double>> mu_b(nseg), mu(nseg), eps(nseg), t_en(nseg), chi(nseg), t_f(nseg);
  std::vector<SegmentAnalysis> series(nseg);  // the per-sample series, moved into the result
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<Pose> X_MB(nseg), X_MG(nseg);
  VecX psi_dot(robot.num_psi());
  const size_t T = log.t.size();
  for (size_t i = 0; i < T; ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 < T ? i + 1 : i;
    psi_dot = (log.psi[b] - log.psi[a]) / (log.t[b] - log.t[a]);
    kinematics::forward_kinematics(robot, ws, log.psi[i]);
    for (size_t k = 0; k < nseg; ++k) {
      // A segment's base disk: the previous sensor, carried through any stage in between by
      // the model at the commanded Psi.
      const Pose& X_prev_sensor = k == 0 ? log.base[i] : log.end[i][k - 1];
      const Pose& X_0prev = k == 0 ? kinematics::stage_base_frame(robot, ws, segs[0])
                                   : ws.X_0[static_cast<size_t>(segs[k - 1])];
      const Pose& X_0base = kinematics::stage_base_frame(robot, ws, segs[k]);
      X_MB[k] = X_prev_sensor * (X_0prev.inverse() * X_0base);
      X_MG[k] = log.end[i][k];
    }
    det.update_tracker(log.t[i], log.psi[i], psi_dot, X_MB, X_MG);
    for (size_t k = 0; k < nseg; ++k) {
      const SmdSample& s = det.smd(static_cast<int>(k)).last();
      if (s.valid) {
        series[k].smd_t.push_back(s.t);
        series[k].mu_b_series.push_back(s.enabled ? s.mu_b : kNaN);
        series[k].epsilon_series.push_back(s.enabled ? s.epsilon : kNaN);
        series[k].cusum_series.push_back(s.cusum);
      }
      if (!s.valid || !s.enabled) continue;
      mu_b[k].push_back(s.mu_b);
      mu[k].push_back(s.mu);
      eps[k].push_back(s.epsilon);
      t_en[k].push_back(s.t);
    }
    if (log.has_forces) {
      const MatX& J = kinematics::joint_jacobian(robot, ws, log.psi[i]);
      if (log.has_model_forces) {
        det.update_forces(log.t[i], log.psi[i], psi_dot, J, log.tau_lc[i], log.tau_model[i]);
      } else {
        const VecX& tau_model = statics::actuation_forces(robot, *sws, log.psi[i], Vec6::Zero());
        det.update_forces(log.t[i], log.psi[i], psi_dot, J, log.tau_lc[i], tau_model);
      }
      for (size_t k = 0; k < nseg; ++k) {
        chi[k].push_back(det.jfd().state().segments[k].chi);
        t_f[k].push_back(log.t[i]);
        series[k].chi_series.push_back(det.jfd().state().segments[k].chi);
        series[k].xi_series.push_back(det.jfd().state().segments[k].xi);
      }
    }
  }
  det.finish(log.t.back());

  CollisionAnalysis out;
  out.robot = robot.name();
  out.source = log.source;
  out.samples = static_cast<int>(T);
  out.rate_hz = log.rate_hz;
  out.zeta = options.smd.zeta_used();
  out.lag_s = options.smd.filter.lag_s();
  for (size_t k = 0; k < nseg; ++k) {
    SegmentAnalysis a = std::move(series[k]);
    a.name = robot.stage(segs[k]).name;
    a.smd = summarize(mu_b[k], t_en[k]);
    a.smd_raw = summarize(mu[k], t_en[k]);
    a.epsilon = summarize(eps[k], t_en[k]);
    a.jfd = summarize(chi[k], t_f[k]);
    if (!t_en[k].empty()) {
      a.enabled_from = t_en[k].front();
      a.enabled_to = t_en[k].back();
    }
    a.collision = det.segments()[k];
    out.segments.push_back(std::move(a));
  }
  out.events = det.events();
  out.whole_arm = det.whole_arm();
  return out;
}

}  // namespace tendril::sensing
