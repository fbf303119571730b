#pragma once
// The built-in experiments' entry points (one line each; the table is in ../experiment.cpp).

#include "tendril/app/experiment.hpp"

namespace tendril::app::experiments {

ExperimentResult run_csc_phase_lag(const ExperimentOptions& options);  // csc_control.cpp
ExperimentResult run_csc_quintic(const ExperimentOptions& options);  // csc_control.cpp
ExperimentResult run_force_regulation(const ExperimentOptions& options);  // force_regulation.cpp
ExperimentResult run_collision_stats(const ExperimentOptions& options);  // collision_stats.cpp
ExperimentResult run_contact_estimation(const ExperimentOptions& options);  // contact_estimation.cpp
ExperimentResult run_shape_estimation(const ExperimentOptions& options);  // mapping.cpp
ExperimentResult run_stiffness_imaging(const ExperimentOptions& options);  // mapping.cpp

}  // namespace tendril::app::experiments
