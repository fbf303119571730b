#pragma once
// Pieces shared by the force-regulated scans (palpation.cpp) and the runner's hybrid controller
// (hybrid_loop.cpp), not installed: an arc-length parametrised path, the pressing contact of a
// direction, and the tip force sensor's wrench moved to the tip. Allocation-free after setup.

#include <algorithm>
#include <string>
#include <vector>

#include "tendril/control/hybrid.hpp"
#include "tendril/hal/robot_interface.hpp"
#include "tendril/math/types.hpp"

namespace tendril::app::detail {

/// An arc-length parametrised polyline (setup allocates; at() does not).
struct Polyline {
  std::vector<Vec3> p;
  std::vector<double> s;
  double length() const { return s.empty() ? 0.0 : s.back(); }
  void build(const std::vector<Vec3>& pts) {
    p = pts;
    s.assign(pts.size(), 0.0);
    for (size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + (pts[i] - pts[i - 1]).norm();
  }
  /// Point and unit direction at arc length x (clamped to [0, length]).
  void at(double x, Vec3& point, Vec3& dir) const {
    x = std::clamp(x, 0.0, length());
    size_t i = 1;
    while (i + 1 < p.size() && s[i] < x) ++i;
    const double seg = s[i] - s[i - 1];
    const double a = seg > 0.0 ? (x - s[i - 1]) / seg : 0.0;
    point = p[i - 1] + a * (p[i] - p[i - 1]);
    dir = seg > 0.0 ? Vec3((p[i] - p[i - 1]) / seg) : Vec3::Zero();
  }
};

/// The contact of a probe pressing along the unit `direction` ({0}): the contact normal is
/// -direction. type: "point", "line" (with the line direction) or "plane".
inline control::ContactDescription pressing_contact(const std::string& type, const Vec3& direction,
                                                    const Vec3& line) {
  if (type == "line") return control::line_contact(-direction, line);
  if (type == "plane") return control::plane_contact(-direction);
  return control::point_contact(-direction);
}

/// The tip force/torque sensor's wrench (state interfaces from ft_index: world frame, about the
/// last segment's end disk at p_disk_0) as the environment-on-robot wrench about the tip p_tip_0,
/// both in {0}; R_WB rotates {0} into the world frame.
inline Vec6 tip_sensor_wrench(const hal::RobotInterface& hw, const Mat3& R_WB, const Vec3& p_disk_0,
                              const Vec3& p_tip_0) {
  const int ft = hw.ft_index();
  Vec6 F0;
  Vec3 f_W, m_W;
  for (int i = 0; i < 3; ++i) {
    f_W[i] = hw.state().value(ft + i);
    m_W[i] = hw.state().value(ft + 3 + i);
  }
  F0.head<3>() = R_WB.transpose() * f_W;
  F0.tail<3>() = R_WB.transpose() * m_W;
  return control::shift_wrench(F0, p_disk_0, p_tip_0);
}

}  // namespace tendril::app::detail
