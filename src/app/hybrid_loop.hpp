#pragma once
// Hybrid motion/force control in the runner (`controller.type: hybrid`, Bajo 2013 Ch. V, Fig.
// V.2), not installed: the force source (intrinsic estimator with the V.14 tables of a
// calibration scan run at the start, or the tip force sensor), the approach and the engage on
// sensed contact, the force set-point profile, the motion along the free directions (hold, the
// scenario's trajectory, or a raster as in app/palpation), disengaging and contact-loss
// handling; the recorded force signals, the metrics of docs/scenarios.md and the report's plots.
//
// The controller sees only the load cells (or the tip sensor) and its own commanded
// configuration; the plant's true contact force is recorded beside it for scoring.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hybrid_common.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/app/report.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/control/hybrid.hpp"
#include "tendril/hal/robot_interface.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/uncertainty_table.hpp"

namespace tendril::app {

/// Tables of the intrinsic force source (shared between runs of the same set-up).
struct HybridCalibration {
  std::vector<statics::UncertaintyTable> tables;  ///< V.14, one per segment (empty: none)
  std::unique_ptr<statics::UncertaintyTable> force_calibration;  ///< may be null
  std::vector<statics::CapstanFriction> capstan;  ///< per segment (empty: none)
  int scan_samples = 0;
  double simulated_time = 0.0;  ///< [s] of calibration on the plant
  double force_rms_before = 0.0, force_rms_after = 0.0;  ///< [N] force calibration fit
  bool cached = false;  ///< taken from an earlier run in this process
};

/// The calibration a hybrid scenario asks for (intrinsic source, table: scan), run on a plant
/// with the scenario's options in free space, or taken from the cache of this process (the key
/// is the robot, the plant, the rates, the start configuration, the scan options and the seed).
std::shared_ptr<const HybridCalibration> hybrid_calibration(const Scenario& scenario, const model::Robot& robot,
                                                            const VecX& psi0);

class HybridLoop {
 public:
  struct Event {
    double t;
    const char* what;
  };

  /// Throws InputError for a scenario the robot cannot run with hybrid control.
  HybridLoop(const Scenario& scenario, const model::Robot& robot, hal::RobotInterface& hw, Recorder& rec,
             double dt_force);

  /// Sets Psi = psi0 (full motion control) and returns the joint command q_des (m).
  const VecX& start(const VecX& psi0);
  /// One force-loop tick at time t (the hal state was read after the last plant step): the
  /// force source, the state machine, the controller. psi_ref: the trajectory's configuration
  /// (motion type trajectory). Allocation-free.
  void tick(double t, const VecX& psi_ref);

  const VecX& psi() const { return hc_.psi(); }
  const VecX& q_des() const { return hc_.q_des(); }
  bool engaged() const { return hc_.engaged(); }

  /// Writes the hybrid columns of a recorder row; truth: the plant's ground truth of the step.
  void record(double* row, const PlantTruth& truth) const;
  void metrics(const Recorder& rec, std::map<std::string, double>& M) const;
  void report(const Recorder& rec, ReportData& data) const;
  const std::vector<Event>& events() const { return events_; }
  void clear_events() { events_.clear(); }
  const HybridCalibration* calibration() const { return calibration_.get(); }

 private:
  enum class Phase { kApproach, kEngaged, kRetract, kHold };
  enum class Motion { kHold, kTrajectory, kRaster };  ///< controller.hybrid.motion.type
  double reference(double t) const;
  void event(double t, const char* what);
  /// Leaves hybrid control at tip position p: full motion control, retracting from there.
  void start_retract(double t, const Vec3& p, const char* what);

  const Scenario& sc_;
  const HybridSpec& h_;
  const model::Robot& robot_;
  hal::RobotInterface& hw_;
  double dt_f_;
  Vec3 d_ = Vec3::UnitX();  ///< pressing direction {0}
  Mat3 R_WB_ = Mat3::Identity();
  Vec3 p_WB_ = Vec3::Zero();
  bool intrinsic_ = true;
  int seg_stage_ = 0;
  std::shared_ptr<const HybridCalibration> calibration_;
  control::HybridController hc_;
  std::unique_ptr<control::IntrinsicWrenchSensor> sensor_;
  control::ContactDescription contact_;
  statics::ContactPrior prior_;
  kinematics::Workspace ws_, ws_ref_;
  detail::Polyline raster_;
  VecX tau_, lambda_none_;
  Vec6 w_s_ = Vec6::Zero(), w_ref_ = Vec6::Zero(), t_des_ = Vec6::Zero();

  Phase phase_ = Phase::kApproach;
  Motion motion_ = Motion::kHold;   ///< h.motion, read once
  bool retract_on_loss_ = false;    ///< h.on_contact_loss == "retract", read once
  double f_ref_ = 0.0, f_sensed_ = 0.0;
  double t_engage_ = -1.0, t_phase_ = 0.0, low_time_ = 0.0;
  double approach_ = 0.0;        ///< [m] travelled along d while approaching
  double s_path_ = 0.0;          ///< [m] along transit + raster
  bool paused_ = false, path_done_ = false, have_last_ref_ = false;
  Vec3 anchor_ = Vec3::Zero();   ///< tip where the current phase started ({0})
  Vec3 target_ = Vec3::Zero();   ///< tip position the motion branch tracks ({0})
  Vec3 last_ref_tip_ = Vec3::Zero();
  int loss_detected_ = 0;
  std::vector<Event> events_;

  int c_ref_ = -1, c_sensed_ = -1, c_true_ = -1, c_engaged_ = -1, c_target_ = -1, c_gap_ = -1;
};

}  // namespace tendril::app
