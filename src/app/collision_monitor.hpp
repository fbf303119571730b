#pragma once
// Online collision detection in the runner (Bajo 2013, Ch. IV): the sensing layer's
// CollisionDetector fed from the hal at the tracker rate (SMD) and the force rate (JFD), its
// reaction applied to the command, its signals recorded, and the metrics of the run
// (docs/sensing.md "In the runner", docs/experiments.md). Internal to the app layer; the Loop
// owns one when the scenario enables `sensing.collision`.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tendril/app/loop.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/hal/robot_interface.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/sensing/collision.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::app {

/// The detector options a scenario asks for (tracker error model from plant.tracker, filter
/// rate from rates.tracker). Throws InputError for options the detector rejects.
sensing::CollisionOptions collision_options(const Scenario& scenario);

class CollisionMonitor {
 public:
  /// Declares the recorded columns in rec (before its rows are reserved). Throws InputError
  /// when the hal lacks the trackers the SMD needs.
  /// options: nullptr for collision_options(scenario).
  CollisionMonitor(const Scenario& scenario, const model::Robot& robot,
                   const hal::RobotInterface& hw, Recorder& rec,
                   const sensing::CollisionOptions* options = nullptr);

  /// Holds the coordinates the reaction stops (their values when it started) in psi_cmd, rates
  /// zero in psi_dot_cmd. No allocation.
  void apply_reaction(VecX& psi_cmd, VecX& psi_dot_cmd);
  /// One tracker sample at t (after the hal read): the command of that instant. No allocation.
  void tracker_sample(double t, const VecX& psi_cmd, const VecX& psi_dot_cmd,
                      const hal::RobotInterface& hw);
  /// One load-cell sample at t. No allocation.
  void force_sample(double t, const VecX& psi_cmd, const hal::RobotInterface& hw);
  /// The plant's contacts after a tick (ground truth, for the metrics only): onsets of contact
  /// per segment at the joint rate. No allocation.
  void contact_sample(double t, const PlantTruth& truth);
  /// Writes this monitor's columns of a recorded row; truth gives the plant's contact flags.
  void record(double* row, const PlantTruth& truth) const;
  /// Estimated contact points of the located segments in W at the command psi_cmd; appends
  /// (segment, p_W, sigma, sigma_std) while out has capacity. No allocation within capacity.
  struct Estimated {
    int segment;
    Vec3 p_W;
    double sigma, sigma_std;
  };
  int estimated_contacts(const VecX& psi_cmd, Estimated* out, int capacity);

  /// Metrics of the run (names in docs/experiments.md) from the detector and the recorded
  /// contact flags.
  void metrics(const Recorder& rec, std::map<std::string, double>& M) const;
  /// Report: per segment an SMD plot (mu_b, epsilon, detections, true contact), JFD when on,
  /// and one fact line per detected segment.
  void report(const Recorder& rec, const std::map<std::string, double>& M, ReportData& data) const;

  const sensing::CollisionDetector& detector() const { return det_; }

 private:
  const model::Robot& robot_;
  CollisionSpec spec_;
  bool smd_on_ = true, jfd_on_ = false;
  int nseg_ = 0;
  sensing::CollisionDetector det_;
  kinematics::Workspace ws_;
  std::unique_ptr<statics::StaticsWorkspace> sws_;
  std::vector<int> tracker_end_;  // per segment: hal tracker index at its end disk
  int tracker_base_ = -1;
  std::vector<Pose> X_MB_, X_MG_;
  VecX effort_, psi_hold_;
  VecX force_psi_prev_, force_psi_dot_;  // the command at the previous force sample, its rate
  double force_t_prev_ = 0.0;
  bool force_started_ = false;
  std::vector<bool> held_;
  bool hold_all_ = false;
  std::vector<std::vector<double>> detections_;  // per segment: SMD detection instants
  std::vector<double> last_detect_;              // per segment, for rearming
  std::vector<std::vector<double>> jfd_detections_;  // per segment: JFD detection instants
  std::vector<double> jfd_last_detect_;          // per segment, for rearming the JFD
  std::vector<bool> jfd_latched_;                // per segment: the JFD's flag at the last sample
  std::vector<std::vector<double>> onsets_;      // per segment: plant contact onsets [s]
  std::vector<double> last_on_;                  // per segment: last instant in contact [s]
  int c_smd_ = -1, c_eps_ = -1, c_smd_flag_ = -1, c_jfd_ = -1, c_xi_ = -1, c_jfd_flag_ = -1,
      c_contact_ = -1;
};

}  // namespace tendril::app
