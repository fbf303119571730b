#include "tendril/math/trajectory.hpp"

#include <algorithm>

namespace tendril::math {

double quintic_blend(double tau, double* ds) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  if (ds) *ds = 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
  return t3 * (10.0 - 15.0 * tau + 6.0 * t2);
}

void quintic(const Eigen::Ref<const VecX>& x0, const Eigen::Ref<const VecX>& x1, double t0, double T,
             double t, Eigen::Ref<VecX> x, Eigen::Ref<VecX> x_dot) {
  double ds = 0.0;
  const double s = quintic_blend((t - t0) / T, &ds);
  if (t < t0 || t > t0 + T) ds = 0.0;
  x = x0 + s * (x1 - x0);
  x_dot = (ds / T) * (x1 - x0);
}

}  // namespace tendril::math
