#include "tendril/sensing/pose_rate.hpp"

#include <cmath>

#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"

namespace tendril::sensing {

namespace {
constexpr double kRechartAngle = 0.25;  // rad: keeps the chart's curvature negligible
}  // namespace

bool PoseRateOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (window < 3 || window > kMaxRateWindow || window % 2 == 0) {
    return fail("filter.window: must be odd and in [3, " + std::to_string(kMaxRateWindow) +
                "] samples (got " + std::to_string(window) + ")");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    return fail("filter.rate_hz: must be positive and finite");
  }
  return true;
}

double PoseRateOptions::slope_gain() const {
  const double n = window;
  return std::sqrt(12.0 / (n * (n * n - 1.0)));
}

Mat3 so3_left_jacobian(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  double c1, c2;  // (1 - cos a)/a^2, (a - sin a)/a^3
  if (a2 < 1e-4) {
    c1 = 0.5 - a2 / 24.0 * (1.0 - a2 / 30.0);
    c2 = 1.0 / 6.0 - a2 / 120.0 * (1.0 - a2 / 42.0);
  } else {
    const double a = std::sqrt(a2);
    c1 = (1.0 - std::cos(a)) / a2;
    c2 = (a - std::sin(a)) / (a2 * a);
  }
  const Mat3 K = math::skew(phi);
  Mat3 J = Mat3::Identity();
  J.noalias() += c1 * K;
  J.noalias() += c2 * (K * K);
  return J;
}

PoseRateFilter::PoseRateFilter(const Options& options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError(why);
}

void PoseRateFilter::reset() {
  state_ = State{};
  out_ = PoseRate{};
}

namespace {

void refresh_sums(const PoseRateOptions& options, PoseRateState& s) {
  const int N = options.window;
  s.s0_p.setZero();
  s.s1_p.setZero();
  s.s0_phi.setZero();
  s.s1_phi.setZero();
  for (int j = 0; j < s.count; ++j) {
    const auto i = static_cast<size_t>((s.oldest + j) % N);
    s.s0_p += s.p[i];
    s.s1_p += static_cast<double>(j) * s.p[i];
    s.s0_phi += s.phi[i];
    s.s1_phi += static_cast<double>(j) * s.phi[i];
  }
  s.since_refresh = 0;
}

void rechart(const PoseRateOptions& options, PoseRateState& s, const Mat3& R_new_ref) {
  const int N = options.window;
  const Mat3 R_new_T = R_new_ref.transpose();
  for (int j = 0; j < s.count; ++j) {
    const auto i = static_cast<size_t>((s.oldest + j) % N);
    const Mat3 R_i = math::exp_so3(s.phi[i]) * s.R_ref;
    s.phi[i] = math::log_so3(R_i * R_new_T);
  }
  s.R_ref = R_new_ref;
  refresh_sums(options, s);
}

}  // namespace

void pose_rate_update(const PoseRateOptions& options, PoseRateState& s, const Pose& X,
                      const std::array<double, kRatePayload>& payload, PoseRate& out) {
  const int N = options.window;
  if (s.count == 0) s.R_ref = X.R;
  Vec3 phi_new = math::log_so3(X.R * s.R_ref.transpose());
  if (phi_new.norm() > kRechartAngle) {
    rechart(options, s, X.R);
    phi_new.setZero();
  }
  if (s.count < N) {
    const auto i = static_cast<size_t>((s.oldest + s.count) % N);
    const double j = s.count;
    s.p[i] = X.p;
    s.phi[i] = phi_new;
    s.payload[i] = payload;
    s.s0_p += X.p;
    s.s1_p += j * X.p;
    s.s0_phi += phi_new;
    s.s1_phi += j * phi_new;
    ++s.count;
  } else {
    const auto i = static_cast<size_t>(s.oldest);
    const double last = N - 1;
    // Shift: every index drops by one, the oldest leaves, the new one enters at N - 1.
    s.s1_p += s.p[i] - s.s0_p + last * X.p;
    s.s0_p += X.p - s.p[i];
    s.s1_phi += s.phi[i] - s.s0_phi + last * phi_new;
    s.s0_phi += phi_new - s.phi[i];
    s.p[i] = X.p;
    s.phi[i] = phi_new;
    s.payload[i] = payload;
    s.oldest = (s.oldest + 1) % N;
    if (++s.since_refresh >= 8 * N) refresh_sums(options, s);  // bounds round-off drift of the sums
  }
  out.valid = s.count == N;
  if (!out.valid) return;
  const double c = 0.5 * (N - 1);
  const double D = N * (static_cast<double>(N) * N - 1.0) / 12.0;  // sum (j - c)^2
  const double per_s = options.rate_hz / D;
  out.p = s.s0_p / N;
  out.v = (s.s1_p - c * s.s0_p) * per_s;
  const Vec3 phi_c = s.s0_phi / N;
  const Vec3 phi_dot = (s.s1_phi - c * s.s0_phi) * per_s;
  out.w.noalias() = so3_left_jacobian(phi_c) * phi_dot;
  out.payload = s.payload[static_cast<size_t>((s.oldest + (N - 1) / 2) % N)];
}

const PoseRate& PoseRateFilter::update(const Pose& X_BG,
                                       const std::array<double, kRatePayload>& payload) {
  pose_rate_update(options_, state_, X_BG, payload, out_);
  return out_;
}

}  // namespace tendril::sensing
