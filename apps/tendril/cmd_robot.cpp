// `tendril robot show ROBOT`: the resolved description of a robot.

#include <memory>
#include <numbers>
#include <ostream>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::cli {
namespace {

struct ShowOptions {
  std::string robot;
  bool json = false;
};

Json tube_json(const model::Tube& t) {
  return Json{{"E", number_json(t.E)}, {"od", number_json(t.od)}, {"id", number_json(t.id)}};
}

Json stage_json(const model::Stage& stage) {
  Json j{{"type", model::stage_type_name(stage.type)}, {"name", stage.name}};
  switch (stage.type) {
    case model::StageType::kSegment: {
      const model::SegmentParams& s = stage.segment;
      j["length"] = number_json(s.length);
      j["pitch_radius"] = number_json(s.pitch_radius);
      j["backbone_angles"] = Json::array();
      for (double phi : s.backbone_angles) j["backbone_angles"].push_back(number_json(phi));
      j["disks"] = s.disks;
      j["passive"] = s.passive;
      j["primary"] = tube_json(s.primary);
      j["secondary"] = tube_json(s.secondary);
      j["theta_min"] = number_json(s.theta_min);
      j["theta_max"] = number_json(s.theta_max);
      j["actuators"] = s.actuators;
      break;
    }
    case model::StageType::kInsertion:
      j["axis"] = vector_json(stage.insertion.axis);
      j["min"] = number_json(stage.insertion.min);
      j["max"] = number_json(stage.insertion.max);
      break;
    case model::StageType::kPlanar:
      j["x_min"] = number_json(stage.planar.x_min);
      j["x_max"] = number_json(stage.planar.x_max);
      j["z_min"] = number_json(stage.planar.z_min);
      j["z_max"] = number_json(stage.planar.z_max);
      break;
    case model::StageType::kWristRoll:
      j["radius"] = number_json(stage.wrist.radius);
      j["gamma_min"] = number_json(stage.wrist.gamma_min);
      j["gamma_max"] = number_json(stage.wrist.gamma_max);
      j["line_radius"] = number_json(stage.wrist.line_radius);
      j["line_angle"] = number_json(stage.wrist.line_angle);
      break;
    case model::StageType::kToolOffset:
      j["X"] = pose_json(stage.tool.X);
      break;
  }
  return j;
}

std::string describe_stage(const model::Stage& stage) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  switch (stage.type) {
    case model::StageType::kSegment: {
      const model::SegmentParams& s = stage.segment;
      std::string d = "L=" + format_number(s.length * 1e3, 4) +
                      " mm, r=" + format_number(s.pitch_radius * 1e3, 4) + " mm, " +
                      std::to_string(s.backbone_angles.size()) + " backbones, " +
                      std::to_string(s.disks) + " disks, theta in [" +
                      format_number(s.theta_min * kDeg, 4) + ", " +
                      format_number(s.theta_max * kDeg, 4) + "] deg";
      if (s.passive) d += ", passive";
      return d;
    }
    case model::StageType::kInsertion:
      return "axis [" + format_number(stage.insertion.axis.x()) + ", " +
             format_number(stage.insertion.axis.y()) + ", " +
             format_number(stage.insertion.axis.z()) + "], range [" +
             format_number(stage.insertion.min * 1e3, 4) + ", " +
             format_number(stage.insertion.max * 1e3, 4) + "] mm";
    case model::StageType::kPlanar:
      return "x in [" + format_number(stage.planar.x_min * 1e3, 4) + ", " +
             format_number(stage.planar.x_max * 1e3, 4) + "] mm, z in [" +
             format_number(stage.planar.z_min * 1e3, 4) + ", " +
             format_number(stage.planar.z_max * 1e3, 4) + "] mm";
    case model::StageType::kWristRoll:
      return "r_w=" + format_number(stage.wrist.radius * 1e3, 4) + " mm, gamma in [" +
             format_number(stage.wrist.gamma_min * kDeg, 4) + ", " +
             format_number(stage.wrist.gamma_max * kDeg, 4) + "] deg";
    case model::StageType::kToolOffset:
      return "p=[" + format_number(stage.tool.X.p.x() * 1e3, 4) + ", " +
             format_number(stage.tool.X.p.y() * 1e3, 4) + ", " +
             format_number(stage.tool.X.p.z() * 1e3, 4) + "] mm";
  }
  return {};
}

int run_show(Context& ctx, const ShowOptions& opts) {
  const model::Robot robot = load_robot_arg(opts.robot);
  if (opts.json) {
    Json stages = Json::array();
    for (const model::Stage& stage : robot.stages()) stages.push_back(stage_json(stage));
    print_json(ctx.out(), Json{{"name", robot.name()},
                               {"summary", robot.summary()},
                               {"source", robot.source()},
                               {"X_WB", pose_json(robot.X_WB())},
                               {"psi_names", robot.psi_names()},
                               {"q_names", robot.q_names()},
                               {"stages", stages}});
    return 0;
  }
  std::ostream& out = ctx.out();
  out << robot.name() << ": " << robot.summary() << "\n"
      << "source: " << robot.source() << "\n"
      << robot.num_stages() << " stages, " << robot.num_psi() << " configuration coordinates, "
      << robot.num_q() << " actuators\n\n";
  Table stages({"STAGE", "TYPE", "PSI", "PARAMETERS"});
  for (const model::Stage& stage : robot.stages()) {
    std::string psi;
    for (int i = 0; i < stage.psi_count; ++i) {
      if (i > 0) psi += ", ";
      psi += robot.psi_names()[static_cast<size_t>(stage.psi_offset + i)];
    }
    stages.add_row({stage.name, model::stage_type_name(stage.type), psi, describe_stage(stage)});
  }
  stages.print(out);
  out << "\nactuators (q): ";
  for (int i = 0; i < robot.num_q(); ++i) {
    out << (i > 0 ? ", " : "") << robot.q_names()[static_cast<size_t>(i)];
  }
  out << "\n";
  return 0;
}

void setup_robot(CLI::App& app, Context& ctx) {
  auto* robot = app.add_subcommand("robot", "Inspect a robot description");
  robot->require_subcommand(1);
  auto* show = robot->add_subcommand("show", "Print the resolved description of a robot");
  auto opts = std::make_shared<ShowOptions>();
  show->add_option("ROBOT", opts->robot, "Built-in preset name or path to a description file")
      ->required();
  show->add_flag("--json", opts->json, "Print the description as JSON");
  ctx.on_run(show, [opts](Context& c) { return run_show(c, *opts); });
}

const CommandRegistrar kRobot("robot", setup_robot);

}  // namespace
}  // namespace tendril::cli
