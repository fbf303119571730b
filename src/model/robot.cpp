#include "tendril/model/robot.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "tendril/model/error.hpp"

namespace tendril::model {

namespace {

constexpr double kPi = 3.14159265358979323846;
std::atomic<std::uint64_t> g_next_robot_id{1};

[[noreturn]] void fail(const RobotDescription& d, const std::string& where, const std::string& what) {
  throw InputError(d.source.empty() ? where + ": " + what : d.source + ": " + where + ": " + what);
}

std::string stage_field(int i, const std::string& field) {
  return "stages[" + std::to_string(i) + "]" + (field.empty() ? "" : "." + field);
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * kPi); }

}  // namespace

double Tube::area() const { return kPi / 4.0 * (od * od - id * id); }
double Tube::second_moment() const { return kPi / 64.0 * (std::pow(od, 4) - std::pow(id, 4)); }
double Tube::polar_moment() const { return 2.0 * second_moment(); }

const char* stage_type_name(StageType type) {
  switch (type) {
    case StageType::kSegment: return "segment";
    case StageType::kInsertion: return "insertion";
    case StageType::kPlanar: return "planar";
    case StageType::kWristRoll: return "wrist_roll";
    case StageType::kToolOffset: return "tool_offset";
  }
  return "?";
}

Robot::Robot(RobotDescription description) : d_(std::move(description)), id_(g_next_robot_id++) {
  if (d_.name.empty()) fail(d_, "name", "must not be empty");
  if (d_.stages.empty()) fail(d_, "stages", "a robot needs at least one stage");
  std::set<std::string> names;
  int psi = 0;
  bool rotating_stage_seen = false;  // wrist roll or tool offset: no segment may follow
  std::vector<int> segments_so_far;
  for (int i = 0; i < num_stages(); ++i) {
    Stage& st = d_.stages[static_cast<size_t>(i)];
    if (st.name.empty()) fail(d_, stage_field(i, "name"), "must not be empty");
    if (!names.insert(st.name).second) {
      fail(d_, stage_field(i, "name"), "duplicate stage name '" + st.name + "'");
    }
    st.psi_offset = psi;
    st.q_offset = static_cast<int>(actuators_.size());
    st.segment_index = -1;
    auto add_psi = [&](const std::string& n, double lo, double hi) {
      psi_names_.push_back(n);
      psi_min_.conservativeResize(psi + 1);
      psi_max_.conservativeResize(psi + 1);
      psi_min_[psi] = lo;
      psi_max_[psi] = hi;
      ++psi;
    };
    auto add_actuator = [&](const std::string& n, ActuatorKind kind) {
      Actuator a;
      a.name = n;
      a.kind = kind;
      a.stage = i;
      actuators_.push_back(a);
      q_names_.push_back(n);
    };
    switch (st.type) {
      case StageType::kSegment: {
        SegmentParams& s = st.segment;
        if (rotating_stage_seen) {
          fail(d_, stage_field(i, "type"),
               "a continuum segment cannot follow a wrist roll or tool offset");
        }
        if (!(s.length > 0.0)) fail(d_, stage_field(i, "length"), "must be positive");
        if (s.disks < 2) fail(d_, stage_field(i, "disks"), "must be at least 2 (base and end disk)");
        if (!(s.primary.od > 0.0)) fail(d_, stage_field(i, "primary.od"), "must be positive");
        if (!(s.primary.id >= 0.0 && s.primary.id < s.primary.od)) {
          fail(d_, stage_field(i, "primary.id"), "must be in [0, od)");
        }
        if (!(s.theta_min < s.theta_max)) {
          fail(d_, stage_field(i, "theta_min"), "must be below theta_max");
        }
        st.segment_index = num_segments_++;
        segment_stages_.push_back(i);
        segments_so_far.push_back(i);
        add_psi(st.name + ".theta", s.theta_min, s.theta_max);
        add_psi(st.name + ".delta", -std::numeric_limits<double>::infinity(),
                std::numeric_limits<double>::infinity());
        if (s.passive) {
          if (!s.backbone_angles.empty()) {
            fail(d_, stage_field(i, "backbone_angles"), "a passive segment has no backbones of its own");
          }
          break;
        }
        if (!(s.pitch_radius > 0.0)) fail(d_, stage_field(i, "pitch_radius"), "must be positive");
        if (s.backbone_angles.size() < 3) {
          fail(d_, stage_field(i, "backbone_angles"),
               "an active segment needs at least 3 secondary backbones (got " +
                   std::to_string(s.backbone_angles.size()) + ")");
        }
        if (!(s.secondary.od > 0.0)) fail(d_, stage_field(i, "secondary.od"), "must be positive");
        if (!(s.secondary.id >= 0.0 && s.secondary.id < s.secondary.od)) {
          fail(d_, stage_field(i, "secondary.id"), "must be in [0, od)");
        }
        const int m = static_cast<int>(s.backbone_angles.size());
        if (s.actuators.empty()) {
          for (int b = 0; b < m; ++b) s.actuators.push_back({b});
        }
        std::vector<int> used(static_cast<size_t>(m), 0);
        const int first_backbone = static_cast<int>(backbones_.size());
        for (int b = 0; b < m; ++b) {
          Backbone bb;
          bb.stage = i;
          bb.local_index = b;
          bb.radius = s.pitch_radius;
          bb.angle = s.backbone_angles[static_cast<size_t>(b)];
          bb.through = segments_so_far;
          backbones_.push_back(bb);
        }
        for (size_t g = 0; g < s.actuators.size(); ++g) {
          const std::vector<int>& group = s.actuators[g];
          const std::string where = stage_field(i, "actuators[" + std::to_string(g) + "]");
          if (group.empty()) fail(d_, where, "an actuator group needs at least one backbone");
          for (int b : group) {
            if (b < 0 || b >= m) {
              fail(d_, where, "backbone " + std::to_string(b + 1) + " does not exist (the segment has " +
                                  std::to_string(m) + ")");
            }
            if (used[static_cast<size_t>(b)]++) {
              fail(d_, where, "backbone " + std::to_string(b + 1) + " is driven by two actuators");
            }
          }
          const double phi0 = s.backbone_angles[static_cast<size_t>(group.front())];
          for (size_t j = 1; j < group.size(); ++j) {
            const double phi = s.backbone_angles[static_cast<size_t>(group[j])];
            if (std::abs(wrap_angle(phi - phi0 - kPi)) > 1e-6) {
              fail(d_, where, "coupled backbones must be diametrically opposite (backbone " +
                                  std::to_string(group[j] + 1) + " is not opposite backbone " +
                                  std::to_string(group.front() + 1) + ")");
            }
          }
          add_actuator(st.name + ".b" + std::to_string(group.front() + 1), ActuatorKind::kBackbone);
          Actuator& a = actuators_.back();
          for (size_t j = 0; j < group.size(); ++j) {
            const int gb = first_backbone + group[j];
            a.backbones.push_back(gb);
            backbones_[static_cast<size_t>(gb)].actuator = static_cast<int>(actuators_.size()) - 1;
            backbones_[static_cast<size_t>(gb)].sign = j == 0 ? 1.0 : -1.0;
          }
        }
        for (int b = 0; b < m; ++b) {
          if (!used[static_cast<size_t>(b)]) {
            fail(d_, stage_field(i, "actuators"), "backbone " + std::to_string(b + 1) + " has no actuator");
          }
        }
        break;
      }
      case StageType::kInsertion: {
        const double n = st.insertion.axis.norm();
        if (!(n > 0.0)) fail(d_, stage_field(i, "axis"), "must be a non-zero vector");
        st.insertion.axis /= n;
        if (!(st.insertion.min < st.insertion.max)) fail(d_, stage_field(i, "min"), "must be below max");
        add_psi(st.name, st.insertion.min, st.insertion.max);
        add_actuator(st.name, ActuatorKind::kInsertion);
        break;
      }
      case StageType::kPlanar: {
        const PlanarParams& p = st.planar;
        if (!(p.x_min < p.x_max)) fail(d_, stage_field(i, "x_min"), "must be below x_max");
        if (!(p.z_min < p.z_max)) fail(d_, stage_field(i, "z_min"), "must be below z_max");
        add_psi(st.name + ".x", p.x_min, p.x_max);
        add_psi(st.name + ".z", p.z_min, p.z_max);
        add_actuator(st.name + ".x", ActuatorKind::kPlanarX);
        add_actuator(st.name + ".z", ActuatorKind::kPlanarZ);
        break;
      }
      case StageType::kWristRoll: {
        rotating_stage_seen = true;
        const WristRollParams& w = st.wrist;
        if (!(w.radius > 0.0)) fail(d_, stage_field(i, "radius"), "must be positive");
        if (!(w.gamma_min < w.gamma_max)) fail(d_, stage_field(i, "gamma_min"), "must be below gamma_max");
        if (w.line_radius < 0.0) fail(d_, stage_field(i, "line_radius"), "must not be negative");
        add_psi(st.name + ".gamma", w.gamma_min, w.gamma_max);
        add_actuator(st.name, ActuatorKind::kWrist);
        if (w.line_radius > 0.0) {
          Backbone bb;
          bb.stage = i;
          bb.local_index = -1;
          bb.radius = w.line_radius;
          bb.angle = w.line_angle;
          bb.through = segments_so_far;
          bb.actuator = static_cast<int>(actuators_.size()) - 1;
          backbones_.push_back(bb);
          actuators_.back().backbones.push_back(static_cast<int>(backbones_.size()) - 1);
        }
        break;
      }
      case StageType::kToolOffset: {
        rotating_stage_seen = true;
        const Mat3& R = st.tool.X.R;
        if (!((R.transpose() * R - Mat3::Identity()).norm() < 1e-9) || !(R.determinant() > 0.0)) {
          fail(d_, stage_field(i, "rotation"), "is not a rotation matrix");
        }
        break;
      }
    }
    st.psi_count = psi - st.psi_offset;
    st.q_count = static_cast<int>(actuators_.size()) - st.q_offset;
  }
  for (Backbone& bb : backbones_) {
    bb.cos_angle = std::cos(bb.angle);
    bb.sin_angle = std::sin(bb.angle);
  }
  psi_home_ = VecX::Zero(psi);
  for (int i = 0; i < num_stages(); ++i) {
    const Stage& st = d_.stages[static_cast<size_t>(i)];
    if (st.type == StageType::kSegment) psi_home_[st.psi_offset] = kTheta0;
  }
  psi_home_ = psi_home_.cwiseMax(psi_min_).cwiseMin(psi_max_);
}

int Robot::psi_index(const std::string& n) const {
  for (size_t i = 0; i < psi_names_.size(); ++i) {
    if (psi_names_[i] == n) return static_cast<int>(i);
  }
  throw InputError("robot '" + name() + "' has no configuration coordinate '" + n + "'");
}

int Robot::stage_index(const std::string& n) const {
  for (int i = 0; i < num_stages(); ++i) {
    if (stage(i).name == n) return i;
  }
  throw InputError("robot '" + name() + "' has no stage '" + n + "'");
}

}  // namespace tendril::model
