#pragma once
// Trajectories in configuration space: quintic rest-to-rest and sinusoids.

#include "tendril/math/types.hpp"

namespace tendril::math {

/// Quintic rest-to-rest blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on tau in [0, 1] (zero
/// velocity and acceleration at both ends), with its first derivative ds/dtau.
double quintic_blend(double tau, double* ds_dtau = nullptr);

/// Rest-to-rest quintic from x0 to x1 starting at t0 over duration T (> 0): writes x(t) and
/// x_dot(t) (sizes of x0). Before t0 it holds x0, after t0 + T it holds x1.
void quintic(const Eigen::Ref<const VecX>& x0, const Eigen::Ref<const VecX>& x1, double t0, double T,
             double t, Eigen::Ref<VecX> x, Eigen::Ref<VecX> x_dot);

}  // namespace tendril::math
