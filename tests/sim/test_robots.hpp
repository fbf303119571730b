#pragma once
// Robots built in code for the plant tests (the shapes of the reference's presets), and the
// built-in presets when the loader provides them.

#include <string>
#include <vector>

#include "tendril/model/robot.hpp"

namespace tendril::sim::testing {

inline model::Stage make_segment(const std::string& name, double L, double r, double od,
                                 double id, double angle0) {
  model::Stage st;
  st.type = model::StageType::kSegment;
  st.name = name;
  st.segment.length = L;
  st.segment.pitch_radius = r;
  const double kPi = 3.14159265358979323846;
  st.segment.backbone_angles = {angle0, angle0 + 2.0 * kPi / 3.0, angle0 + 4.0 * kPi / 3.0};
  st.segment.disks = 8;
  st.segment.primary.od = od;
  st.segment.primary.id = id;
  st.segment.secondary.od = od;
  st.segment.secondary.id = id;
  st.segment.theta_min = 0.0;
  st.segment.theta_max = 1.5707963267948966;
  st.segment.line.backlash = 20e-6;
  st.segment.line.wrap_angle = 1.0;
  return st;
}

/// Three segments of Table "bajo3seg" (seed-figures.md): 50/49/45 mm, r = 3 mm.
inline model::Robot three_segment_robot() {
  model::RobotDescription d;
  d.name = "bajo3seg_code";
  d.source = "test";
  d.stages.push_back(make_segment("seg1", 0.050, 0.003, 0.000889, 0.000762, 0.0));
  d.stages.push_back(make_segment("seg2", 0.049, 0.003, 0.000635, 0.000508, 0.6981317007977318));
  d.stages.push_back(make_segment("seg3", 0.045, 0.003, 0.000406, 0.0, 1.3962634015954636));
  return model::Robot(d);
}

inline model::Robot one_segment_robot(bool insertion = false) {
  model::RobotDescription d;
  d.name = "probe_code";
  d.source = "test";
  d.stages.push_back(make_segment("seg1", 0.0175, 0.0018, 0.0003, 0.0, 0.0));
  if (insertion) {
    model::Stage ins;
    ins.type = model::StageType::kInsertion;
    ins.name = "insertion";
    d.stages.insert(d.stages.begin(), ins);
  }
  return model::Robot(d);
}

inline model::Robot two_segment_robot() {
  model::RobotDescription d;
  d.name = "two_code";
  d.source = "test";
  d.stages.push_back(make_segment("seg1", 0.050, 0.003, 0.000889, 0.000762, 0.0));
  d.stages.push_back(make_segment("seg2", 0.040, 0.003, 0.000635, 0.000508, 1.0471975511965976));
  return model::Robot(d);
}

}  // namespace tendril::sim::testing
