#pragma once
// Signal analysis for experiments: least-squares sinusoid fits (phase lag, amplitude ratio) and
// the settling of an error signal after a disturbance.

#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::math {

/// y(t) ~ c + a sin(w t) + b cos(w t) at a known frequency, by linear least squares.
struct SinusoidFit {
  double amplitude = 0.0;  ///< sqrt(a^2 + b^2), units of y
  double phase = 0.0;      ///< phi of amplitude sin(w t + phi) [rad], in (-pi, pi]
  double offset = 0.0;     ///< c
  double rms_residual = 0.0;
  int samples = 0;
};

/// Fits a sinusoid of frequency `frequency` [Hz] to the samples (t[i], y[i]) with t in
/// [t_begin, t_end); non-finite samples are skipped. Needs at least 3 samples that span the
/// window; otherwise samples = 0 and the rest is zero.
SinusoidFit fit_sinusoid(const std::vector<double>& t, const std::vector<double>& y, double frequency,
                         double t_begin, double t_end);

/// Phase lag of `actual` behind `desired` [rad], both fitted at `frequency` over the whole
/// periods of [t_begin, t_end) (the window is shortened to an integer number of periods from
/// t_begin). Positive when actual lags. Wrapped to (-pi, pi]. `amplitude_ratio` (optional)
/// receives |actual| / |desired|. NaN when a fit fails.
double phase_lag(const std::vector<double>& t, const std::vector<double>& desired,
                 const std::vector<double>& actual, double frequency, double t_begin, double t_end,
                 double* amplitude_ratio = nullptr);

/// Recovery after a disturbance at t0: the first time t_r >= t0 after which |e(t)| <= band for
/// every later sample, minus t0 [s]. 0 when |e| never leaves the band after t0; NaN when the last
/// sample is outside the band (not recovered). Non-finite samples are skipped.
double recovery_time(const std::vector<double>& t, const std::vector<double>& e, double t0, double band);

}  // namespace tendril::math
