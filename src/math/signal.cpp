#include "tendril/math/signal.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace tendril::math {

SinusoidFit fit_sinusoid(const std::vector<double>& t, const std::vector<double>& y, double frequency,
                         double t_begin, double t_end) {
  SinusoidFit fit;
  const double w = 2.0 * M_PI * frequency;
  // Normal equations of [1, sin, cos] (3 x 3), accumulated.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  int n = 0;
  const size_t N = std::min(t.size(), y.size());
  for (size_t i = 0; i < N; ++i) {
    if (!(t[i] >= t_begin && t[i] < t_end) || !std::isfinite(y[i])) continue;
    const Eigen::Vector3d r(1.0, std::sin(w * t[i]), std::cos(w * t[i]));
    A.noalias() += r * r.transpose();
    rhs += r * y[i];
    ++n;
  }
  if (n < 3 || !(frequency > 0.0)) return fit;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(std::abs(ldlt.vectorD().minCoeff()) > 1e-12 * A.trace())) return fit;
  const Eigen::Vector3d x = ldlt.solve(rhs);
  fit.offset = x[0];
  fit.amplitude = std::hypot(x[1], x[2]);
  fit.phase = std::atan2(x[2], x[1]);  // a sin + b cos = A sin(w t + phi), tan(phi) = b / a
  double ss = 0.0;
  for (size_t i = 0; i < N; ++i) {
    if (!(t[i] >= t_begin && t[i] < t_end) || !std::isfinite(y[i])) continue;
    const double r = y[i] - (x[0] + x[1] * std::sin(w * t[i]) + x[2] * std::cos(w * t[i]));
    ss += r * r;
  }
  fit.rms_residual = std::sqrt(ss / n);
  fit.samples = n;
  return fit;
}

double phase_lag(const std::vector<double>& t, const std::vector<double>& desired,
                 const std::vector<double>& actual, double frequency, double t_begin, double t_end,
                 double* amplitude_ratio) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (amplitude_ratio) *amplitude_ratio = kNaN;
  if (!(frequency > 0.0) || !(t_end > t_begin)) return kNaN;
  const double periods = std::floor((t_end - t_begin) * frequency + 1e-9);
  if (periods < 1.0) return kNaN;
  const double end = t_begin + periods / frequency;
  const SinusoidFit d = fit_sinusoid(t, desired, frequency, t_begin, end);
  const SinusoidFit a = fit_sinusoid(t, actual, frequency, t_begin, end);
  if (d.samples == 0 || a.samples == 0 || !(d.amplitude > 0.0)) return kNaN;
  if (amplitude_ratio) *amplitude_ratio = a.amplitude / d.amplitude;
  return std::remainder(d.phase - a.phase, 2.0 * M_PI);
}

double recovery_time(const std::vector<double>& t, const std::vector<double>& e, double t0, double band) {
  const size_t N = std::min(t.size(), e.size());
  double last_out = -1.0;  // time of the last sample outside the band
  bool any = false, last_outside = false;
  for (size_t i = 0; i < N; ++i) {
    if (!(t[i] >= t0) || !std::isfinite(e[i])) continue;
    any = true;
    last_outside = std::abs(e[i]) > band;
    if (last_outside) last_out = t[i];
  }
  if (!any || last_outside) return std::numeric_limits<double>::quiet_NaN();
  if (last_out < 0.0) return 0.0;
  // The first sample back inside the band after the last excursion.
  for (size_t i = 0; i < N; ++i) {
    if (t[i] > last_out && std::isfinite(e[i])) return t[i] - t0;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace tendril::math
