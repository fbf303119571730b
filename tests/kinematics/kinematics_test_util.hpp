#pragma once
// Shared helpers for the kinematics tests: finite differences, random configurations and a
// robot built in code that uses every stage type.

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::test {

inline constexpr double kPi = 3.14159265358979323846;

/// Every stage type once: planar stage, passive segment, insertion, a 3-backbone segment,
/// a 4-backbone segment with coupled opposing backbones, a wrist whose line crosses the
/// segments, and a rotated tool offset.
inline model::Robot synthetic_robot() {
  model::RobotDescription d;
  d.name = "synthetic";
  d.source = "synthetic";
  d.X_WB.R = math::rot_x(0.3) * math::rot_z(0.2);
  d.X_WB.p = Vec3(0.01, -0.02, 0.03);
  model::Stage planar;
  planar.type = model::StageType::kPlanar;
  planar.name = "parallel";
  d.stages.push_back(planar);
  model::Stage stem;
  stem.type = model::StageType::kSegment;
  stem.name = "stem";
  stem.segment.length = 0.08;
  stem.segment.passive = true;
  stem.segment.primary = {0.002, 0.0, 6.5e10, 2.44e10};
  d.stages.push_back(stem);
  model::Stage ins;
  ins.type = model::StageType::kInsertion;
  ins.name = "insertion";
  ins.insertion.axis = Vec3(0.0, 0.0, 1.0);
  d.stages.push_back(ins);
  model::Stage s1;
  s1.type = model::StageType::kSegment;
  s1.name = "seg1";
  s1.segment.length = 0.05;
  s1.segment.pitch_radius = 0.003;
  s1.segment.backbone_angles = {0.0, 2.0 * kPi / 3.0, 4.0 * kPi / 3.0};
  s1.segment.primary = {0.000889, 0.000762, 6.5e10, 2.44e10};
  s1.segment.secondary = {0.000889, 0.000762, 6.5e10, 2.44e10};
  d.stages.push_back(s1);
  model::Stage s2 = s1;
  s2.name = "seg2";
  s2.segment.length = 0.03;
  s2.segment.pitch_radius = 0.0025;
  s2.segment.backbone_angles = {0.3, 0.3 + kPi / 2.0, 0.3 + kPi, 0.3 + 1.5 * kPi};
  s2.segment.actuators = {{0, 2}, {1, 3}};
  d.stages.push_back(s2);
  model::Stage w;
  w.type = model::StageType::kWristRoll;
  w.name = "wrist";
  w.wrist.radius = 0.001;
  w.wrist.line_radius = 0.0035;
  w.wrist.line_angle = -kPi / 4.0;
  d.stages.push_back(w);
  model::Stage tool;
  tool.type = model::StageType::kToolOffset;
  tool.name = "tool";
  tool.tool.X.R = math::rot_y(0.4);
  tool.tool.X.p = Vec3(0.001, 0.002, 0.01);
  d.stages.push_back(tool);
  return model::Robot(std::move(d));
}

/// A random configuration: segments anywhere in [0, pi/2] (a quarter of the samples within
/// 1e-7 of straight, some exactly straight), delta in [-pi, pi], other coordinates in limits.
inline VecX random_psi(const model::Robot& robot, std::mt19937_64& rng, int index) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX psi(robot.num_psi());
  for (const model::Stage& st : robot.stages()) {
    for (int c = 0; c < st.psi_count; ++c) {
      const int j = st.psi_offset + c;
      if (st.type == model::StageType::kSegment && c == 0) {
        const int mode = index % 8;
        if (mode == 0) psi[j] = model::kTheta0;                                   // exactly straight
        else if (mode == 1) psi[j] = model::kTheta0 - 1e-7 * (2.0 * u(rng) - 1.0);  // |Theta| < 1e-6
        else psi[j] = 1e-3 + (model::kTheta0 - 1e-3) * u(rng);
      } else if (st.type == model::StageType::kSegment) {
        psi[j] = -kPi + 2.0 * kPi * u(rng);
      } else {
        const double lo = robot.psi_min()[j], hi = robot.psi_max()[j];
        psi[j] = lo + (hi - lo) * u(rng);
      }
    }
  }
  return psi;
}

/// Twist-like difference of two rotations: vee(dR R^T) for R(+h) and R(-h), divided by 2h.
inline Vec3 angular_rate(const Mat3& R_plus, const Mat3& R_minus, const Mat3& R, double h) {
  const Mat3 dR = (R_plus - R_minus) / (2.0 * h);
  const Mat3 W = dR * R.transpose();
  return Vec3(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

/// Relative error ||A - B|| / max(||B||, floor) in the Frobenius norm.
inline double relative_error(const MatX& A, const MatX& B, double floor = 1e-12) {
  return (A - B).norm() / std::max(B.norm(), floor);
}

}  // namespace tendril::test
