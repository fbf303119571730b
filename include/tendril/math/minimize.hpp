#pragma once
// One-dimensional minimisation by golden-section search: the bracket [lo, hi] shrinks by the
// golden ratio per iteration, one evaluation each (plus two to start). For a unimodal f on the
// bracket it converges to the minimum; otherwise to a local one. Header-only, no allocation;
// f is any callable double -> double.

namespace tendril::math {

inline constexpr double kGoldenRatioConjugate = 0.6180339887498949;  ///< (sqrt(5) - 1) / 2

/// Golden-section search of f on [lo, hi] for `iterations` steps (2 + iterations evaluations).
/// Returns the smaller of the two interior values left at the end and writes its abscissa to x.
template <class F>
double golden_section_minimize(F&& f, double lo, double hi, int iterations, double& x) {
  constexpr double g = kGoldenRatioConjugate;
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double fa = f(a), fb = f(b);
  for (int it = 0; it < iterations; ++it) {
    if (fa < fb) {
      hi = b;
      b = a;
      fb = fa;
      a = hi - g * (hi - lo);
      fa = f(a);
    } else {
      lo = a;
      a = b;
      fa = fb;
      b = lo + g * (hi - lo);
      fb = f(b);
    }
  }
  x = fa < fb ? a : b;
  return fa < fb ? fa : fb;
}

}  // namespace tendril::math
