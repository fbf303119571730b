#include "control_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "app_util.hpp"
#include "tendril/math/signal.hpp"

namespace tendril::app::detail {

namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

std::vector<double> column(const Recorder& rec, int c) {
  std::vector<double> v(static_cast<size_t>(rec.rows()));
  for (int r = 0; r < rec.rows(); ++r) v[static_cast<size_t>(r)] = rec.at(r, c);
  return v;
}


}  // namespace

std::string frequency_tag(double hz) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", hz);
  std::string s = buf;
  std::replace(s.begin(), s.end(), '.', '_');
  return "f" + s;
}

void add_control_metrics(const Scenario& sc, const model::Robot& robot, const Recorder& rec,
                         const ControlMetricColumns& cols, const std::string& ctrl,
                         std::map<std::string, double>& M) {
  if (rec.rows() < 2) return;
  const std::vector<double> t = column(rec, cols.t);
  const double t_end = t.back() + 0.5 * (t.back() - t[t.size() - 2]);

  // Phase lag of the true coordinate behind the desired one: least-squares sinusoids at the known
  // frequency over the whole periods after the transient (the first period, and at least 1 s).
  const TrajectorySpec& tr = sc.trajectory;
  if (tr.type == "sinusoid" && tr.frequency > 0.0) {
    const int i = robot.psi_index(tr.coordinate);
    const double begin = tr.start + std::max(1.0 / tr.frequency, 1.0);
    double ratio = 0.0;
    const double lag = math::phase_lag(t, column(rec, cols.psi_des + i), column(rec, cols.psi_true + i),
                                       tr.frequency, begin, t_end, &ratio);
    if (std::isfinite(lag)) {
      const std::string key = ctrl + "." + tr.coordinate + "." + frequency_tag(tr.frequency);
      M["phase_lag_deg." + key] = lag * kRad2Deg;
      M["amplitude_ratio." + key] = ratio;
    }
  }

  // Recovery after a tip wrench switched on at t0 > 0: band = max(0.5 deg, 2 x the RMS error over
  // the second before t0); recovery_time_s = time until the error stays within the band.
  const PlantSpec& p = sc.plant;
  const double t0 = p.tip_wrench_start;
  if (p.tip_wrench.norm() > 0.0 && t0 > 0.0 && t0 < t.back()) {
    for (int i = 0; i < robot.num_psi(); ++i) {
      const std::string& name = robot.psi_names()[static_cast<size_t>(i)];
      if (!detail::is_angle_coordinate(name)) continue;
      const std::vector<double> d = column(rec, cols.psi_des + i), a = column(rec, cols.psi_true + i);
      std::vector<double> e(d.size());
      double pre = 0.0, peak = 0.0;
      int n_pre = 0;
      for (size_t r = 0; r < e.size(); ++r) {
        e[r] = a[r] - d[r];
        if (!std::isfinite(e[r])) continue;
        if (t[r] >= t0 - 1.0 && t[r] < t0) {
          pre += e[r] * e[r];
          ++n_pre;
        }
        if (t[r] >= t0) peak = std::max(peak, std::abs(e[r]));
      }
      if (n_pre == 0) continue;
      const double band = std::max(0.5 / kRad2Deg, 2.0 * std::sqrt(pre / n_pre));
      M["disturbance.max_error_deg." + name] = peak * kRad2Deg;
      M["disturbance.band_deg." + name] = band * kRad2Deg;
      const double rt = math::recovery_time(t, e, t0, band);
      // Not recovered by the end of the run: NaN (null in summary.json; a check on it fails).
      M["recovery_time_s." + name] = rt;
      M["recovered." + name] = std::isfinite(rt) ? 1.0 : 0.0;
    }
  }
}

}  // namespace tendril::app::detail
