#pragma once
// The runner's tick, as an object so tests and benchmarks can drive it one tick at a time.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tendril/app/report.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/control/motion.hpp"
#include "tendril/control/redundancy.hpp"
#include "tendril/control/teleop.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/sensing/collision.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::app {

/// A sampled master device: stylus pose and clutch at a time.
class MasterSource {
 public:
  virtual ~MasterSource() = default;
  virtual control::MasterSample sample(double t) const = 0;
};

/// A recorded master motion (the CSV of load_master_csv in scenario.hpp): linear interpolation
/// of the position, normalised linear interpolation of the quaternion.
std::unique_ptr<MasterSource> make_csv_master(const std::string& path);

/// Scripted targets: tip poses in {0}, each held `hold` seconds, turned into stylus poses that
/// Algorithm 1 maps back onto those targets (so the whole master path is exercised).
std::unique_ptr<MasterSource> scripted_master(const std::vector<Pose>& targets, double hold,
                                              const Pose& X_0_slave_start,
                                              const control::MasterMappingOptions& mapping);

/// Columns of the time series, fixed before the run; rows preallocated.
class Recorder {
 public:
  int add_column(const std::string& name, const std::string& unit);
  void reserve_rows(int rows);
  /// Starts a row (NaN-filled) and returns its values to write; no allocation within capacity.
  double* new_row();
  int rows() const { return rows_; }
  int columns() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<std::string>& units() const { return units_; }
  double at(int row, int col) const { return data_[static_cast<size_t>(row) * names_.size() + static_cast<size_t>(col)]; }
  int column(const std::string& name) const;  ///< -1 when absent
  /// Column `col` of every row, each value times `scale` (a plot's time base or signal).
  std::vector<double> column_values(int col, double scale = 1.0) const;
  /// Column `col` as a report series named `name` in `unit`, each value times `scale`.
  ReportSeries series(int col, double scale, const std::string& name, const std::string& unit) const;
  /// Forgets the recorded rows, keeping the columns and the capacity.
  void clear_rows() { rows_ = 0; }
  /// CSV text: a header of names and one line per row, numbers in shortest round-trip form.
  std::string csv() const;

 private:
  std::vector<std::string> names_, units_;
  std::vector<double> data_;
  int rows_ = 0, capacity_ = 0;
};

class CollisionMonitor;  // online collision detection (sensing.collision), src/app
class HybridLoop;        // hybrid motion/force control (controller.type hybrid), src/app

/// One run in progress: set up from a scenario, advanced by tick(), finished by finish().
class Loop {
 public:
  /// collision_options replaces the detector options the scenario's sensing.collision section
  /// gives (when that section enables detection); nullptr: the scenario's.
  Loop(const Scenario& scenario, const model::Robot& robot, Simulation& sim,
       const sensing::CollisionOptions* collision_options = nullptr);
  ~Loop();

  int num_ticks() const { return num_ticks_; }
  double dt() const { return dt_; }
  /// Advances one joint-rate tick (k = 0 .. num_ticks-1). Allocation-free.
  void tick(int k);
  /// Forgets what was recorded so far (benchmarks that tick beyond the scenario's duration).
  void rewind();
  /// Metrics, checks and the report data of the run so far.
  RunResult finish() const;
  const Recorder& recorder() const { return rec_; }
  /// The online collision detector, or nullptr when the scenario does not enable it.
  const CollisionMonitor* collision() const { return collision_.get(); }
  /// The hybrid motion/force controller, or nullptr when the scenario's controller is not hybrid.
  const HybridLoop* hybrid() const { return hybrid_.get(); }
  /// Report of the run (replay frames, plots, metrics); see report.hpp.
  void fill_report(ReportData& data, const RunResult& result) const;

 private:
  void input_tick(int k, double t);
  void feedback_tick(double t);
  void measure_configuration();
  void record(double t);
  void capture_frame(double t);
  void event(double t, const char* what, int segment);

  const Scenario& sc_;
  const model::Robot& robot_;
  Simulation& sim_;
  hal::RobotInterface& hw_;
  int n_ = 0, m_ = 0, nseg_ = 0;
  double dt_ = 0.001;
  int num_ticks_ = 0;
  int div_config_ = 8, div_tracker_ = 8, div_master_ = 8, div_record_ = 8, div_replay_ = 40;

  kinematics::Workspace ws_, ws_meas_;
  std::unique_ptr<statics::StaticsWorkspace> sws_;
  VecX psi_d_, psi_dot_d_, psi_cmd_, psi_meas_, psi_true_, q_cmd_, q_meas_, effort_, lambda_, epsilon_;
  VecX lo_, hi_, psi_next_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> measured_;
  std::unique_ptr<control::ConfigurationSpaceController> csc_;
  std::unique_ptr<control::MasterMapping> mapping_;
  std::unique_ptr<control::RedundancyResolver> resolver_;
  std::unique_ptr<control::ResectoscopeFixture> fixture_;
  control::FixtureCommand fixture_cmd_;
  control::TwistProfileOptions profile_;
  control::RateLimits limits_;
  std::unique_ptr<MasterSource> master_;
  control::MasterSample master_sample_;
  Pose X_des_;
  double vf_violation_max_ = 0.0;
  // Telemanipulation: largest actuator speed of q(Psi_cmd) [m/s], the model's last tracking
  // error (|p_e| [m], zeta [rad], |p_e . z_tool| [m], angle between the tool axes [rad]) and
  // the rates rejected as non-finite.
  VecX q_prev_;
  double max_joint_speed_ = 0.0;
  std::array<double, 4> teleop_model_error_{};
  int rate_rejections_ = 0;
  int sinusoid_index_ = -1;  ///< Psi index of a sinusoid trajectory's coordinate
  std::vector<int> tracker_of_segment_;  ///< tracker index at each segment's end disk (-1)
  int tracker_base_ = -1;
  PlantTruth truth_;

  Recorder rec_;
  int c_t_ = 0, c_psi_d_ = 0, c_psi_cmd_ = 0, c_psi_true_ = 0, c_psi_meas_ = 0, c_q_cmd_ = 0,
      c_q_meas_ = 0, c_effort_ = 0, c_tip_true_ = 0, c_tip_des_ = 0, c_ori_err_ = 0, c_contact_ = 0,
      c_residual_ = 0;

  // Replay frames, preallocated: per frame, points of every segment's centreline.
  std::vector<double> frame_time_;
  std::vector<Vec3> frame_points_;
  std::vector<int> points_per_segment_;
  int points_per_frame_ = 0;
  std::vector<Pose> frame_target_;
  std::vector<bool> frame_has_target_;
  struct FrameContact {
    int frame;
    int segment;
    Vec3 p;
    Vec3 f;
    bool estimated = false;  ///< the detector's estimate (then sigma, sigma_std are set)
    double sigma = 0.0, sigma_std = 0.0;
  };
  std::vector<FrameContact> frame_contacts_;
  int frames_ = 0;

  struct Event { double t; const char* what; int segment; };
  std::vector<Event> events_;
  std::vector<double> first_contact_time_, first_contact_sigma_;
  std::unique_ptr<CollisionMonitor> collision_;
  VecX psi_dot_cmd_;
  size_t collision_events_seen_ = 0;
  int div_force_ = 5;
  std::unique_ptr<HybridLoop> hybrid_;
  VecX psi_ref_;  ///< hybrid: the trajectory's configuration (psi_d_ records the command)
  int command_rejections_ = 0, plant_failures_ = 0;
  double max_residual_ = 0.0;
};

}  // namespace tendril::app
