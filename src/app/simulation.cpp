// The simulation of a scenario: the plant of the `sim` layer with the scenario's options,
// environment and sensors, behind the runner's Simulation interface.

#include <algorithm>
#include <cmath>
#include <vector>

#include "simulation_options.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/sim/plant.hpp"

namespace tendril::app {

namespace {

sim::ObstacleKind obstacle_kind(const std::string& type) {
  if (type == "sphere") return sim::ObstacleKind::kSphere;
  if (type == "cylinder") return sim::ObstacleKind::kCylinder;
  if (type == "plane") return sim::ObstacleKind::kPlane;
  if (type == "straight_tube") return sim::ObstacleKind::kStraightTube;
  if (type == "curved_tube") return sim::ObstacleKind::kCurvedTube;
  if (type == "block") return sim::ObstacleKind::kBlock;
  if (type == "diamond_block") return sim::ObstacleKind::kDiamondBlock;
  throw InputError("environment.obstacles: unknown type '" + type + "'");
}

}  // namespace

// The robot the plant simulates: the scenario may change its lines (friction, backlash); the
// controllers keep the nominal description.
model::Robot plant_robot(const model::Robot& robot, const PlantSpec& spec) {
  model::RobotDescription d = robot.description();
  for (model::Stage& st : d.stages) {
    if (st.type != model::StageType::kSegment) continue;
    if (spec.mu) st.segment.line.mu = *spec.mu;
    if (spec.backlash) st.segment.line.backlash = *spec.backlash;
  }
  return model::Robot(std::move(d));
}

sim::PlantOptions plant_options(const Scenario& sc) {
  const PlantSpec& p = sc.plant;
  sim::PlantOptions o;
  o.statics = p.ideal ? sim::StaticsOptions::ideal() : sim::StaticsOptions{};
  o.statics.gravity = p.gravity && !p.ideal;
  o.servo.rate = sc.rates.joint;
  if (p.servo_kp > 0.0) {
    // PD on a unit mass: kp = w_n^2, kd = 2 zeta w_n.
    const double wn = std::sqrt(p.servo_kp);
    o.servo.bandwidth = wn / (2.0 * M_PI);
    if (p.servo_kd > 0.0) o.servo.damping = p.servo_kd / (2.0 * wn);
  }
  if (p.servo_velocity_limit > 0.0) o.servo.max_velocity = p.servo_velocity_limit;
  if (p.servo_acceleration_limit > 0.0) o.servo.max_acceleration = p.servo_acceleration_limit;
  const TrackerSpec& t = p.tracker;
  o.tracker.rate = sc.rates.tracker;
  o.tracker.jitter_rms_position = t.jitter_position_rms;
  o.tracker.jitter_rms_angle = t.jitter_angle_rms;
  o.tracker.total_rms_position = std::hypot(t.bias_position_rms, t.jitter_position_rms);
  o.tracker.total_rms_angle = std::hypot(t.bias_angle_rms, t.jitter_angle_rms);
  o.tracker.latency = t.latency;
  o.tracker.dropout_probability = t.dropout_rate;
  o.tracker.five_dof = t.five_dof;
  o.tracker_on_base = t.enabled;
  o.tracker_on_segments = t.enabled;
  o.load_cell.noise_rms = p.load_cell_noise;
  o.load_cell.offset = p.load_cell_offset;
  o.tip_force_torque = p.tip_force_sensor;
  o.statics.probe_radius = p.probe_radius;
  for (const ObstacleSpec& s : sc.obstacles) {
    sim::Obstacle ob;
    ob.kind = obstacle_kind(s.type);
    ob.name = s.name;
    ob.center = s.center;
    ob.axis = s.axis.norm() > 0.0 ? Vec3(s.axis.normalized()) : Vec3(Vec3::UnitZ());
    ob.radius = s.radius;
    ob.length = s.length;
    ob.bend_radius = s.bend_radius;
    ob.bend_angle = s.bend_angle;
    ob.X_WT.p = s.center;
    ob.X_WT.R = math::rot_z(s.rpy.z()) * math::rot_y(s.rpy.y()) * math::rot_x(s.rpy.x());
    ob.stiffness = s.stiffness;
    ob.law = s.law == "hunt_crossley" ? sim::ContactLaw::kHuntCrossley : sim::ContactLaw::kLinear;
    ob.exponent = s.exponent;
    if (ob.kind == sim::ObstacleKind::kBlock || ob.kind == sim::ObstacleKind::kDiamondBlock) {
      ob.size = s.size;
      ob.diamond_diagonals = s.diamond_diagonals;
      ob.diamond_height = s.diamond_height;
      ob.diamond_top = s.diamond_top;
      ob.inclusion_stiffness = s.inclusion_stiffness;
      ob.inclusion_point_T = s.inclusion_point;
      ob.inclusion_axis_T = s.inclusion_axis;
      ob.inclusion_width = s.inclusion_width;
    }
    ob.mu = s.mu;
    // Scheduled obstacles exist from `appear` to `disappear` (PlantSimulation::schedule).
    ob.present = !(s.appear > 0.0);
    o.obstacles.push_back(ob);
  }
  return o;
}

namespace {

class PlantSimulation final : public Simulation {
 public:
  PlantSimulation(const model::Robot& robot, const Scenario& sc)
      : robot_(plant_robot(robot, sc.plant)), spec_(sc.plant), plant_(robot_, plant_options(sc), sc.seed),
        dt_(1.0 / sc.rates.joint) {
    for (const ObstacleSpec& s : sc.obstacles) {
      appear_.push_back(s.appear);
      disappear_.push_back(s.disappear);
    }
  }

  hal::RobotInterface& robot() override { return plant_; }

  void initialize(const Eigen::Ref<const VecX>& q) override {
    // Homing: the servos drive the robot from its straight rest state to q, then it settles;
    // this pre-roll is not part of the run.
    plant_.set_position_commands(q);
    const int settle = static_cast<int>(std::lround(1.5 / dt_));
    double t = -settle * dt_;
    for (int k = 0; k < settle; ++k, t += dt_) {
      plant_.write(t, dt_);
      plant_.step(dt_);
    }
  }

  void schedule(double t) override {
    // Obstacles appear (moved in over PlantOptions::obstacle_approach_time, no penetration at
    // the start) and disappear at their times.
    for (size_t k = 0; k < appear_.size(); ++k) {
      const bool present = t >= appear_[k] && t < disappear_[k];
      if (present != plant_.obstacle_present(static_cast<int>(k))) {
        plant_.set_obstacle_present(static_cast<int>(k), present);
      }
    }
    const bool on = t >= spec_.tip_wrench_start && t < spec_.tip_wrench_stop;
    if (on != wrench_on_) {
      plant_.set_tip_wrench(on ? spec_.tip_wrench : Vec6::Zero());
      wrench_on_ = on;
    }
  }

  void step(double dt) override { plant_.step(dt); }

  void truth(PlantTruth& out) const override {
    const sim::StaticsResult& eq = plant_.equilibrium();
    const std::vector<int>& segs = robot_.segment_stages();
    const size_t nseg = segs.size();
    out.X_W_segment_base.resize(nseg);
    out.X_W_segment_end.resize(nseg);
    out.centrelines.resize(nseg);
    for (size_t s = 0; s < nseg; ++s) {
      const int st = segs[s];
      out.X_W_segment_base[s] = st == 0 ? robot_.X_WB() : eq.X_stage[static_cast<size_t>(st - 1)];
      out.X_W_segment_end[s] = eq.X_stage[static_cast<size_t>(st)];
      int count = 0;
      for (int ns : eq.node_stage) count += ns == st;
      out.centrelines[s].resize(static_cast<size_t>(count));
      int i = 0;
      for (size_t n = 0; n < eq.nodes.size(); ++n) {
        if (eq.node_stage[n] == st) out.centrelines[s][static_cast<size_t>(i++)] = eq.nodes[n].p;
      }
    }
    out.X_W_tip = eq.tip;
    out.contacts.reserve(static_cast<size_t>(sim::kMaxContacts));  // once: no allocation in the tick
    out.contacts.resize(eq.contacts.size());
    for (size_t c = 0; c < eq.contacts.size(); ++c) {
      const sim::ContactResult& r = eq.contacts[c];
      PlantTruth::Contact& o = out.contacts[c];
      o.segment = r.stage >= 0 ? robot_.stage(r.stage).segment_index : -1;
      o.sigma = r.sigma;
      o.p_W = r.p_W;
      o.f_W = r.force_W;
    }
    out.line_force_robot = eq.backbone_tension;
    out.converged = eq.converged;
    out.residual = eq.residual;
    out.probe_force_W = eq.probe_force_W;
    out.probe_gap = eq.probe_gap;
  }

 private:
  model::Robot robot_;
  PlantSpec spec_;
  sim::Plant plant_;
  double dt_;
  bool wrench_on_ = false;
  std::vector<double> appear_, disappear_;
};

}  // namespace

std::unique_ptr<Simulation> make_simulation(const model::Robot& robot, const Scenario& scenario) {
  return std::make_unique<PlantSimulation>(robot, scenario);
}

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  const model::Robot robot = model::resolve_robot(sc.robot);
  std::unique_ptr<Simulation> sim = make_simulation(robot, sc);
  return run_scenario(sc, robot, *sim, opt);
}

}  // namespace tendril::app
