// Benchmarks of the sensing layer (names fixed by INTERFACES.md), on synthetic tracker data of
// bajo3seg along the Ch. IV trajectory (sensing/synthetic.hpp).

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_support.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/sensing/contact_location.hpp"
#include "tendril/sensing/displacement.hpp"
#include "tendril/sensing/force_location.hpp"
#include "tendril/sensing/jfd.hpp"
#include "tendril/sensing/smd.hpp"
#include "tendril/sensing/synthetic.hpp"
#include "tendril/statics/actuation.hpp"

namespace {

using namespace tendril;

struct SegmentSamples {
  std::vector<Pose> X_BG, X_MB;  // end disk relative to the base disk; the base disk in M
  std::vector<double> t, theta, delta, theta_dot, delta_dot;
};

// Segment 2 of a noisy Ch. IV run with a contact at disk 3 at t = 2.5 s.
SegmentSamples segment2_samples(const model::Robot& robot) {
  VecX a, b;
  sensing::chapter4_trajectory(a, b);
  sensing::SyntheticTracker tracker{sensing::SyntheticTrackerOptions{}};
  const sensing::SyntheticContact contact{1, 2.5, 3.0 / 7.0 * 0.049};
  const sensing::SyntheticRun run = sensing::synthetic_run(
      robot, a, b, 5.0, 125.0, std::span<const sensing::SyntheticContact>(&contact, 1), &tracker);
  SegmentSamples s;
  for (size_t i = 0; i < run.t.size(); ++i) {
    s.X_BG.push_back(run.base[i][1].inverse() * run.end[i][1]);
    s.X_MB.push_back(run.base[i][1]);
    s.t.push_back(run.t[i]);
    s.theta.push_back(run.psi[i][2]);
    s.delta.push_back(run.psi[i][3]);
    s.theta_dot.push_back(run.psi_dot[i][2]);
    s.delta_dot.push_back(run.psi_dot[i][3]);
  }
  return s;
}

// One SMD update of one segment: filter, model twist, both ISAs, threshold, Algorithm 4.
void sensing_bajo3seg_smd_update(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const SegmentSamples s = segment2_samples(robot);
  sensing::SegmentSmd smd(robot.stage(robot.segment_stages()[1]).segment.length, sensing::SmdOptions{});
  const size_t first = 100, last = 600;  // inside the motion
  for (size_t i = 0; i < first; ++i) smd.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i], s.theta_dot[i], s.delta_dot[i]);
  size_t i = first;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    const sensing::SmdSample& out =
        smd.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i], s.theta_dot[i], s.delta_dot[i]);
    benchmark::DoNotOptimize(out.mu);
    if (++i == last) i = first;
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(sensing_bajo3seg_smd_update)->Name("sensing.bajo3seg.smd_update");

// One displacement-test update of one segment: the model's end disk, the running mean, the
// change over the window (displacement.hpp).
void sensing_bajo3seg_displacement_update(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const SegmentSamples s = segment2_samples(robot);
  sensing::DisplacementDrift d(robot.stage(robot.segment_stages()[1]).segment.length, sensing::DisplacementOptions{});
  const size_t first = 200, last = 600;  // the window full, inside the motion
  for (size_t i = 0; i < first; ++i) d.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i]);
  size_t i = first;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    const sensing::DisplacementSample& out = d.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i]);
    benchmark::DoNotOptimize(out.d);
    if (++i == last) i = first;
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(sensing_bajo3seg_displacement_update)->Name("sensing.bajo3seg.displacement_update");

// One JFD update of the whole robot with the capstan model (9 lines: play states, robot-side
// forces, IV.2 and the threshold of every segment); J_joint and the model forces precomputed
// along the Ch. IV run, load cells with the capstan friction of a line driven by its actuator.
void sensing_bajo3seg_jfd_update(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  VecX a, b;
  sensing::chapter4_trajectory(a, b);
  kinematics::Workspace ws(robot);
  statics::StaticsWorkspace sws(robot);
  std::vector<MatX> J;
  std::vector<VecX> psi, psi_dot, tau_lc, tau_model;
  for (int i = 0; i < 200; ++i) {
    VecX p(6), pd(6);
    math::quintic(a, b, 0.0, 5.0, 1.0 + i * 0.005, p, pd);
    kinematics::forward_kinematics(robot, ws, p);
    J.push_back(kinematics::joint_jacobian(robot, ws, p));
    tau_model.push_back(statics::actuation_forces(robot, sws, p, Vec6::Zero()));
    tau_lc.push_back(1.1 * tau_model.back());
    psi.push_back(p);
    psi_dot.push_back(pd);
  }
  sensing::JfdDetector jfd(robot, sensing::JfdOptions{});
  size_t i = 0;
  double t = 0.0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    benchmark::DoNotOptimize(jfd.update(t, psi[i], psi_dot[i], J[i], tau_lc[i], tau_model[i]));
    t += 0.005;
    if (++i == psi.size()) i = 0;
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(sensing_bajo3seg_jfd_update)->Name("sensing.bajo3seg.jfd_update");

// The SMD history of segment 2's run as contact-location samples: the 63 samples (0.5 s at
// 125 Hz) after t_from, baseline removed.
std::vector<sensing::ContactSample> smd_window(const SegmentSamples& s, double t_from) {
  sensing::SegmentSmd smd(0.049, sensing::SmdOptions{});
  std::vector<sensing::ContactSample> window;
  for (size_t i = 0; i < s.t.size(); ++i) {
    const sensing::SmdSample& o = smd.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i], s.theta_dot[i], s.delta_dot[i]);
    if (o.valid && o.t > t_from && window.size() < 63) {
      const sensing::SmdHistorySample& h = smd.history(smd.state().samples - 1);
      window.push_back({h.theta, h.delta, h.theta_dot, h.delta_dot, h.r_sensed});
    }
  }
  return window;
}

// Allocations, the window's length, and the model (kAuto: 1 when the elastic model was kept)
// and disk of the estimate.
void report_estimate(benchmark::State& state, std::uint64_t allocations,
                     const std::vector<sensing::ContactSample>& window, const sensing::ContactEstimate& est) {
  bench::report_allocations(state, allocations);
  state.counters["window"] = static_cast<double>(window.size());
  state.counters["elastic"] = est.frame == sensing::ContactFrame::kElastic ? 1.0 : 0.0;
  state.counters["disk"] = est.disk;
}

// Algorithm 5 over d0 ... d7 with the sigma refinement, 0.5 s window at 125 Hz (63 samples).
void sensing_bajo3seg_contact_estimate(benchmark::State& state, sensing::ContactFrame frame) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const SegmentSamples s = segment2_samples(robot);
  const std::vector<sensing::ContactSample> window = smd_window(s, 2.55);
  const double theta_c = s.theta[static_cast<size_t>(2.5 * 125)], delta_c = s.delta[static_cast<size_t>(2.5 * 125)];
  sensing::ContactLocationOptions opts;
  opts.frame = frame;
  sensing::ContactEstimate est;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    sensing::estimate_contact_location(0.049, 7, theta_c, delta_c, window, opts, est);
    benchmark::DoNotOptimize(est.sigma);
  }
  report_estimate(state, testing::allocation_count() - before, window, est);
}
// The same with the measured base pose and twist of segment 2 in every sample and at the contact
// instant (BasePoseHistory through the SMD's filter, as CollisionDetector fills them): the base
// moves, so the world-held models evaluate their proximal arc per sample; kAuto.
void sensing_bajo3seg_contact_estimate_moving_base(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const SegmentSamples s = segment2_samples(robot);
  const sensing::SmdOptions smd_options;
  sensing::SegmentSmd smd(0.049, smd_options);
  sensing::BasePoseHistory base(smd_options.filter);
  std::vector<sensing::ContactSample> window;
  sensing::ContactSample at;
  const size_t i_c = static_cast<size_t>(2.5 * 125);
  long contact_index = -1;
  for (size_t i = 0; i < s.t.size(); ++i) {
    const sensing::SmdSample& o = smd.update(s.t[i], s.X_BG[i], s.theta[i], s.delta[i], s.theta_dot[i], s.delta_dot[i]);
    const long index = o.valid ? smd.state().samples - 1 : -1;
    base.update(s.X_MB[i], index);
    if (index >= 0 && contact_index < 0 && o.t >= s.t[i_c]) {
      contact_index = index;
      at.theta = s.theta[i_c];
      at.delta = s.delta[i_c];
      base.fill(index, at);
    }
    if (o.valid && o.t > 2.55 && window.size() < 63) {
      const sensing::SmdHistorySample& h = smd.history(index);
      sensing::ContactSample& w = window.emplace_back();
      w.theta = h.theta;
      w.delta = h.delta;
      w.theta_dot = h.theta_dot;
      w.delta_dot = h.delta_dot;
      w.r_sensed = h.r_sensed;
      base.fill(index, w);
    }
  }
  sensing::ContactLocationOptions opts;
  sensing::ContactEstimate est;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    sensing::estimate_contact_location(0.049, 7, at, window, opts, est);
    benchmark::DoNotOptimize(est.sigma);
  }
  report_estimate(state, testing::allocation_count() - before, window, est);
}
BENCHMARK(sensing_bajo3seg_contact_estimate_moving_base)->Name("sensing.bajo3seg.contact_estimate_moving_base");

// The contact instant searched with the disk (contact.onset_search_s = onset_search_after_s =
// 0.3 s: seven candidate instants 0.1 s apart around the assumed one, stage 1 on every 8th
// window sample, then Algorithm 5 and the refinement at the chosen instant); kAuto.
void sensing_bajo3seg_contact_estimate_instant(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const SegmentSamples s = segment2_samples(robot);
  const std::vector<sensing::ContactSample> window = smd_window(s, 2.85);
  std::vector<sensing::ContactSample> onsets;
  for (int j = 0; j < 7; ++j) {
    const auto i = static_cast<size_t>(std::lround((2.5 + 0.1 * (j <= 3 ? -j : j - 3)) * 125));
    sensing::ContactSample at;
    at.theta = s.theta[i];
    at.delta = s.delta[i];
    onsets.push_back(at);
  }
  sensing::ContactLocationOptions opts;
  opts.onset_search_s = opts.onset_search_after_s = 0.3;
  sensing::ContactEstimate est;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    sensing::estimate_contact_location_and_instant(0.049, 7, onsets, window, opts, est);
    benchmark::DoNotOptimize(est.sigma);
  }
  bench::report_allocations(state, testing::allocation_count() - before);
  state.counters["window"] = static_cast<double>(window.size());
  state.counters["instants"] = static_cast<double>(onsets.size());
}
BENCHMARK(sensing_bajo3seg_contact_estimate_instant)->Name("sensing.bajo3seg.contact_estimate_instant");

// Contact location from the load cells (force_location.hpp) on segment 3 at disk 4: the
// locked-stiffness response G (configuration_stiffness, its pseudo-inverse, J^T K_a J), the base
// frame's Jacobian, 48 candidate arc lengths, the golden section and the uncertainty; 200 Hz
// load-cell samples of the modelled change.
void sensing_bajo3seg_force_locate(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  VecX psi(6);
  psi << 1.1, 0.3, 1.0, -0.5, 0.9, 0.7;
  sensing::ForceLocator loc(robot, {});
  const VecX d = loc.predicted_change(2, 4.0 / 7.0 * 0.045, Vec3(0.2, -0.1, 0.05), psi);
  const VecX zero = VecX::Zero(6);
  for (int i = 0; i <= 200; ++i) loc.update(i * 0.005, psi, i * 0.005 < 0.5 ? zero : d);
  sensing::ForceContactEstimate est;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    loc.estimate(2, 0.4, est);
    benchmark::DoNotOptimize(est.sigma);
  }
  bench::report_allocations(state, testing::allocation_count() - before);
  state.counters["sigma_mm"] = est.sigma * 1e3;
}
BENCHMARK(sensing_bajo3seg_force_locate)->Name("sensing.bajo3seg.force_locate");

// Default: both contact models searched (kAuto: A2 and elastic); the A2, world-fixed and
// elastic models alone for comparison under the same load.
BENCHMARK_CAPTURE(sensing_bajo3seg_contact_estimate, auto, sensing::ContactFrame::kAuto)
    ->Name("sensing.bajo3seg.contact_estimate");
BENCHMARK_CAPTURE(sensing_bajo3seg_contact_estimate, base, sensing::ContactFrame::kBase)
    ->Name("sensing.bajo3seg.contact_estimate_base");
BENCHMARK_CAPTURE(sensing_bajo3seg_contact_estimate, world, sensing::ContactFrame::kWorld)
    ->Name("sensing.bajo3seg.contact_estimate_world");
BENCHMARK_CAPTURE(sensing_bajo3seg_contact_estimate, elastic, sensing::ContactFrame::kElastic)
    ->Name("sensing.bajo3seg.contact_estimate_elastic");

}  // namespace
