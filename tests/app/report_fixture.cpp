#include "report_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"

namespace tendril::testing {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kHold = 0.5;                 // [s] at rest after the motion
constexpr double kSphereRadius = 0.008;       // [m]
constexpr double kFinalPenetration = 0.0015;  // [m] of the surface into the sphere at the end
constexpr double kContactStiffness = 500.0;   // [N/m]
constexpr double kDetectionDelay = 0.12;      // [s] of the "estimated" contact

struct Shape {
  std::vector<std::vector<Vec3>> centrelines;  // per segment, in W
  std::vector<std::vector<Pose>> disks;        // per segment, in W
  Pose tip_W;
};

double disk_radius(const model::SegmentParams& s) { return s.pitch_radius + s.secondary.od; }

Shape shape_at(const model::Robot& robot, kinematics::Workspace& ws, const VecX& psi, int samples) {
  kinematics::forward_kinematics(robot, ws, psi);
  Shape out;
  const Pose& X_W0 = robot.X_WB();
  out.tip_W = X_W0 * ws.tip;
  for (int i : robot.segment_stages()) {
    const model::Stage& st = robot.stage(i);
    const Pose X_WB = X_W0 * kinematics::stage_base_frame(robot, ws, i);
    const double L = st.segment.length;
    const double theta = psi[st.psi_offset], delta = psi[st.psi_offset + 1];
    std::vector<Vec3> line;
    for (int j = 0; j < samples; ++j)
      line.push_back(
          X_WB.transform(kinematics::segment_frame_at(L, theta, delta, L * j / (samples - 1)).p));
    std::vector<Pose> disks;
    for (int j = 0; j < st.segment.disks; ++j)
      disks.push_back(
          X_WB * kinematics::segment_frame_at(L, theta, delta, L * j / (st.segment.disks - 1)));
    out.centrelines.push_back(std::move(line));
    out.disks.push_back(std::move(disks));
  }
  return out;
}

// Closest centreline point of a segment to the sphere centre, as (distance, point).
std::pair<double, Vec3> closest(const std::vector<Vec3>& line, const Vec3& c) {
  std::pair<double, Vec3> best{1e300, Vec3::Zero()};
  for (size_t j = 0; j + 1 < line.size(); ++j) {
    const Vec3 a = line[j], ab = line[j + 1] - line[j];
    const double u = std::clamp((c - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    const Vec3 p = a + u * ab;
    const double d = (p - c).norm();
    if (d < best.first) best = {d, p};
  }
  return best;
}

}  // namespace

double quintic_blend(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

VecX demo_psi(const model::Robot& robot, double t, double duration) {
  if (robot.num_psi() != 6 || robot.num_segments() != 3)
    throw InputError("demo report: robot '" + robot.name() + "' is not a 3-segment robot");
  VecX a(6), b(6);
  a << 72, 0, 72, 0, 72, 45;
  b << 45, 45, 45, -45, 45, 45;
  const double s = quintic_blend(t / duration);
  return kDeg * (a + s * (b - a));
}

app::ReportObstacle demo_sphere(const model::Robot& robot, double duration) {
  // Segment 2's outer surface (disk radius) ends kFinalPenetration inside the sphere, which
  // lies ahead of its last motion: it strikes the sphere late and presses into it.
  kinematics::Workspace ws(robot);
  const int seg2 = robot.segment_stages()[1];
  const double r = disk_radius(robot.stage(seg2).segment);
  const Shape before = shape_at(robot, ws, demo_psi(robot, 0.8 * duration, duration), 17);
  const Shape end = shape_at(robot, ws, demo_psi(robot, duration, duration), 17);
  const Vec3 p_end = end.centrelines[1][12];
  const Vec3 dir = (p_end - before.centrelines[1][12]).normalized();
  app::ReportObstacle o;
  o.kind = app::ObstacleKind::kSphere;
  o.name = "sphere";
  o.radius = kSphereRadius;
  o.p = p_end + dir * (kSphereRadius + r - kFinalPenetration);
  return o;
}

app::ReportData make_demo_report(const model::Robot& robot, const DemoReportOptions& opt) {
  const double T = opt.duration, T_end = opt.duration + kHold;
  kinematics::Workspace ws(robot);
  app::ReportData d;
  d.scenario = "demo-quintic-sphere";
  d.robot = robot.name();
  d.seed = 1;
  d.facts = {{"duration", std::to_string(T_end).substr(0, 3) + " s"},
             {"trajectory", "quintic, 5 s (Ch. IV)"},
             {"source", "kinematics fixture (no plant)"}};

  std::vector<double> disk_r;
  for (int i : robot.segment_stages()) {
    const model::SegmentParams& s = robot.stage(i).segment;
    disk_r.push_back(disk_radius(s));
    d.links.push_back({robot.stage(i).name, 0.55 * s.pitch_radius, disk_radius(s), 0.001});
  }
  const app::ReportObstacle sphere = demo_sphere(robot, T);
  d.obstacles.push_back(sphere);
  app::ReportObstacle tube;
  tube.kind = app::ObstacleKind::kTube;
  tube.name = "access tube";
  tube.p = Vec3(0, 0, -0.03);
  tube.radius = disk_r.front() + 0.0006;
  tube.thickness = 0.0008;
  tube.length = 0.03;
  d.obstacles.push_back(tube);

  // Contacts of every segment with the sphere: surface point, spring force on the robot.
  struct Contacts {
    std::vector<app::ReportContact> list;
    std::vector<double> clearance;  // per segment [m]
  };
  auto contacts_at = [&](const Shape& shape) {
    Contacts c;
    for (size_t k = 0; k < shape.centrelines.size(); ++k) {
      const auto [dist, p] = closest(shape.centrelines[k], sphere.p);
      const double gap = dist - sphere.radius - disk_r[k];
      c.clearance.push_back(gap);
      if (gap < 0.0) {
        const Vec3 n = (p - sphere.p).normalized();
        app::ReportContact contact;
        contact.p_W = sphere.p + sphere.radius * n;
        contact.label = d.links[k].name + " (plant)";
        contact.f_W = kContactStiffness * (-gap) * n;
        c.list.push_back(contact);
      }
    }
    return c;
  };

  // Plots at the sample rate; contact onsets found here, at the finer rate.
  const int n_samples = static_cast<int>(std::lround(T_end * opt.sample_rate)) + 1;
  app::ReportPlot theta{"configuration-theta", "Bending angles \u03b8", "angle", {}, {}, true, {}};
  app::ReportPlot delta{"configuration-delta", "Bending planes \u03b4", "angle", {}, {}, true, {}};
  app::ReportPlot q{"joints", "Backbone length changes q", "length change", {}, {}, true, {}};
  app::ReportPlot tip{"tip-position", "Tip position", "position", {}, {}, true, {}};
  app::ReportPlot clearance{"clearance", "Clearance to the sphere", "distance", {}, {}, true, {}};
  app::ReportPlot force{"contact-force", "Contact force on segment 2", "force", {}, {}, true, {}};
  for (int i : robot.segment_stages()) {
    theta.series.push_back(
        {robot.psi_names()[static_cast<size_t>(robot.stage(i).psi_offset)], "rad", {}});
    delta.series.push_back(
        {robot.psi_names()[static_cast<size_t>(robot.stage(i).psi_offset + 1)], "rad", {}});
    clearance.series.push_back({robot.stage(i).name, "m", {}});
  }
  for (const std::string& name : robot.q_names()) q.series.push_back({name, "m", {}});
  for (const char* axis : {"x", "y", "z"})
    tip.series.push_back({std::string("tip.") + axis, "m", {}});
  force.series.push_back({"|f| seg2", "N", {}});

  double onset = -1.0, release = -1.0, max_force = 0.0, min_clear2 = 1e300;
  double path_length = 0.0, max_speed = 0.0;
  Vec3 last_tip = Vec3::Zero();
  for (int i = 0; i < n_samples; ++i) {
    const double t = i / opt.sample_rate;
    const VecX psi = demo_psi(robot, t, T);
    const Shape shape = shape_at(robot, ws, psi, opt.samples_per_segment);
    const VecX& qv = kinematics::inverse_position(robot, ws, psi);
    const Contacts c = contacts_at(shape);
    for (auto* p : {&theta, &delta, &q, &tip, &clearance, &force}) p->time.push_back(t);
    for (size_t k = 0; k < theta.series.size(); ++k) {
      theta.series[k].values.push_back(psi[2 * static_cast<Eigen::Index>(k)]);
      delta.series[k].values.push_back(psi[2 * static_cast<Eigen::Index>(k) + 1]);
      clearance.series[k].values.push_back(c.clearance[k]);
    }
    for (size_t k = 0; k < q.series.size(); ++k)
      q.series[k].values.push_back(qv[static_cast<Eigen::Index>(k)]);
    for (int k = 0; k < 3; ++k)
      tip.series[static_cast<size_t>(k)].values.push_back(shape.tip_W.p[k]);
    double f2 = 0.0;
    for (const app::ReportContact& ct : c.list)
      if (ct.label.rfind(d.links[1].name, 0) == 0) f2 = ct.f_W->norm();
    force.series[0].values.push_back(f2);
    max_force = std::max(max_force, f2);
    min_clear2 = std::min(min_clear2, c.clearance[1]);
    if (f2 > 0.0 && onset < 0.0) onset = t;
    if (f2 == 0.0 && onset >= 0.0 && release < 0.0) release = t;
    if (i > 0) {
      const double step = (shape.tip_W.p - last_tip).norm();
      path_length += step;
      max_speed = std::max(max_speed, step * opt.sample_rate);
    }
    last_tip = shape.tip_W.p;
  }
  d.plots = {theta, delta, q, tip, clearance, force};

  if (onset >= 0.0) {
    d.events.push_back({onset, "contact seg2"});
    d.events.push_back({onset + kDetectionDelay, "collision detected seg2"});
  }
  if (release >= 0.0) d.events.push_back({release, "contact seg2 ends"});
  d.events.push_back({T, "motion ends"});
  std::sort(d.events.begin(), d.events.end(),
            [](const app::ReportEvent& a, const app::ReportEvent& b) { return a.t < b.t; });

  // Replay frames.
  const int n_frames = static_cast<int>(std::lround(T_end * opt.frame_rate)) + 1;
  for (int i = 0; i < n_frames; ++i) {
    const double t = i / opt.frame_rate;
    const Shape shape = shape_at(robot, ws, demo_psi(robot, t, T), opt.samples_per_segment);
    app::ReportFrame f;
    f.centrelines = shape.centrelines;
    f.disks = shape.disks;
    // The master leads the robot by 80 ms.
    f.target = shape_at(robot, ws, demo_psi(robot, t + 0.08, T), 2).tip_W;
    f.contacts = contacts_at(shape).list;
    if (onset >= 0.0 && t >= onset + kDetectionDelay) {
      for (const app::ReportContact& ct : std::vector<app::ReportContact>(f.contacts)) {
        if (ct.label.rfind(d.links[1].name, 0) != 0) continue;
        app::ReportContact est = ct;
        est.p_W += Vec3(0.0008, -0.0005, 0.0006);
        est.f_W = 0.9 * *ct.f_W;
        est.label = d.links[1].name + " (estimated)";
        est.estimated = true;
        f.contacts.push_back(est);
      }
    }
    d.time.push_back(t);
    d.frames.push_back(std::move(f));
  }

  const Shape final_shape = shape_at(robot, ws, demo_psi(robot, T, T), 2);
  d.metrics["tip.path_length"] = path_length;
  d.metrics["tip.max_speed"] = max_speed;
  d.metrics["tip.final.x"] = final_shape.tip_W.p.x();
  d.metrics["tip.final.y"] = final_shape.tip_W.p.y();
  d.metrics["tip.final.z"] = final_shape.tip_W.p.z();
  d.metrics["contact.onset.seg2"] = onset;
  d.metrics["contact.max_force.seg2"] = max_force;
  d.metrics["clearance.min.seg2"] = min_clear2;
  d.checks.push_back({"contact.onset.seg2 > 0", onset > 0.0, onset, 0.0});
  d.checks.push_back({"contact.max_force.seg2 <= 1 N", max_force <= 1.0, max_force, 1.0});
  d.checks.push_back({"tip.max_speed <= 0.05 m/s", max_speed <= 0.05, max_speed, 0.05});

  d.scenario_yaml =
      "# Demo scenario of the report fixture (kinematics only; the runner fills real runs).\n"
      "# The page must survive text such as </script> in here.\n"
      "name: demo-quintic-sphere\n"
      "robot: " +
      robot.name() +
      "\n"
      "seed: 1\n"
      "duration: 5.5        # s\n"
      "inputs:\n"
      "  - type: quintic\n"
      "    angles: deg\n"
      "    from: [72, 0, 72, 0, 72, 45]\n"
      "    to: [45, 45, 45, -45, 45, 45]\n"
      "    duration: 5.0\n"
      "environment:\n"
      "  obstacles:\n"
      "    - {type: sphere, radius: 0.008, name: \"sphere\"}\n"
      "    - {type: tube, radius: 0.0045, thickness: 0.0008, length: 0.03}\n";
  return d;
}

}  // namespace tendril::testing
