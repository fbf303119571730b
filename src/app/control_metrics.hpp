#pragma once
// Metrics of the Ch. III experiments computed from a run's time series (not installed):
// phase lag of a sinusoid (phase_lag_deg.*, amplitude_ratio.*) and recovery after a tip
// disturbance (recovery_time_s.*, disturbance.*). Definitions in docs/experiments.md.

#include <map>
#include <string>

#include "tendril/app/loop.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::app::detail {

/// Columns of the recorder the metrics read: the first of the n psi_des and psi_true columns.
struct ControlMetricColumns {
  int t = 0, psi_des = 0, psi_true = 0;
};

/// Frequency tag of a metric name: 0.5 Hz -> "f0_5", 2 Hz -> "f2", 0.15 Hz -> "f0_15".
std::string frequency_tag(double hz);

/// Adds the phase-lag metrics (sinusoid trajectories) and the disturbance-recovery metrics (a
/// tip wrench switched on after the start) of a run to `metrics`. `controller` names the
/// controller in the metric names (joint, csc, teleop).
void add_control_metrics(const Scenario& scenario, const model::Robot& robot, const Recorder& rec,
                         const ControlMetricColumns& cols, const std::string& controller,
                         std::map<std::string, double>& metrics);

}  // namespace tendril::app::detail
