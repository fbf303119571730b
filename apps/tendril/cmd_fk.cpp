// `tendril fk ROBOT --psi ...`: forward kinematics, Jacobians, q(Psi) and the centreline.

#include <memory>
#include <numbers>
#include <ostream>
#include <set>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/kinematics/chain.hpp"

namespace tendril::cli {
namespace {

struct FkOptions {
  std::string robot;
  std::string psi;
  bool deg = false;
  std::vector<std::string> contacts;
  int samples = 10;
  bool json = false;
};

/// Applies every --contact SEGMENT:SIGMA, the configuration at contact taken as psi.
void apply_contacts(const model::Robot& robot, kinematics::Workspace& ws, const VecX& psi,
                    const std::vector<std::string>& specs) {
  std::set<int> seen;
  for (const std::string& spec : specs) {
    const std::string where = "--contact " + spec;
    const auto colon = spec.rfind(':');
    if (colon == std::string::npos || colon == 0) {
      throw ArgError(where, "expected SEGMENT:SIGMA, e.g. seg2:0.021");
    }
    const std::string segment = spec.substr(0, colon);
    int stage = -1;
    try {
      stage = robot.stage_index(segment);
    } catch (const InputError& e) { throw ArgError(where, e.what()); }
    const model::Stage& s = robot.stage(stage);
    if (s.type != model::StageType::kSegment) {
      throw ArgError(where, "stage '" + segment + "' is a " + model::stage_type_name(s.type) +
                                " stage, not a continuum segment");
    }
    const double sigma = parse_number(spec.substr(colon + 1), where);
    if (sigma < 0.0 || sigma > s.segment.length) {
      throw ArgError(where, "sigma must lie in [0, " + format_number(s.segment.length) +
                                "] m (the length of " + segment + "), got " +
                                format_number(sigma, 10));
    }
    if (!seen.insert(stage).second) {
      throw ArgError(where, "segment '" + segment + "' already has a contact");
    }
    kinematics::set_contact(robot, ws, stage, sigma, psi[s.psi_offset], psi[s.psi_offset + 1]);
  }
}

int run_fk(Context& ctx, const FkOptions& opts) {
  const model::Robot robot = load_robot_arg(opts.robot);
  const VecX psi = parse_psi(robot, opts.psi, opts.deg);
  if (opts.samples < 2) {
    throw ArgError("--samples",
                   "must be at least 2 (base and end disk), got " + std::to_string(opts.samples));
  }
  kinematics::Workspace ws(robot);
  apply_contacts(robot, ws, psi, opts.contacts);
  kinematics::check_psi(robot, psi);

  const Pose& tip = kinematics::forward_kinematics(robot, ws, psi);
  const Mat6X& J_task = kinematics::task_jacobian(robot, ws);
  const MatX& J_joint = kinematics::joint_jacobian(robot, ws, psi);
  const VecX& q = kinematics::inverse_position(robot, ws, psi);
  std::vector<Vec3> shape;
  kinematics::centreline(robot, ws, opts.samples, shape);

  if (opts.json) {
    Json frames = Json::array();
    for (int i = 0; i < robot.num_stages(); ++i) {
      Json frame = pose_json(ws.X_0[static_cast<size_t>(i)]);
      frame["name"] = robot.stage(i).name + ".end";
      frames.push_back(std::move(frame));
    }
    Json shape_json = Json::array();
    for (const Vec3& p : shape) shape_json.push_back(vector_json(p));
    Json out{{"robot", robot.name()},
             {"psi", vector_json(psi)},
             {"q", vector_json(q)},
             {"tip", pose_json(tip)},
             {"frames", frames},
             {"J_task", matrix_json(J_task)},
             {"J_joint", matrix_json(J_joint)},
             {"shape", shape_json}};
    print_json(ctx.out(), out);
    return 0;
  }

  std::ostream& out = ctx.out();
  constexpr double kDeg = 180.0 / std::numbers::pi;
  out << "robot " << robot.name();
  if (!opts.contacts.empty()) {
    out << ", contacts:";
    for (const std::string& c : opts.contacts) out << " " << c;
  }
  out << "\n\nconfiguration psi\n";
  Table psi_table({"NAME", "VALUE", "UNIT", "DEG"});
  for (int i = 0; i < robot.num_psi(); ++i) {
    const bool angular = is_angular_psi(robot, i);
    psi_table.add_row({robot.psi_names()[static_cast<size_t>(i)], format_number(psi[i], 10),
                       angular ? "rad" : "m", angular ? format_number(psi[i] * kDeg, 8) : ""});
  }
  psi_table.print(out, "  ");

  out << "\njoint values q(psi) [m; wrist actuators r_w*gamma]\n";
  Table q_table({"NAME", "VALUE"});
  for (int i = 0; i < robot.num_q(); ++i) {
    q_table.add_row({robot.q_names()[static_cast<size_t>(i)], format_number(q[i], 10)});
  }
  q_table.print(out, "  ");

  out << "\nframes in the base frame [m]\n";
  Table frames({"FRAME", "X", "Y", "Z"});
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Vec3& p = ws.X_0[static_cast<size_t>(i)].p;
    frames.add_row({robot.stage(i).name + ".end", format_number(p.x(), 9), format_number(p.y(), 9),
                    format_number(p.z(), 9)});
  }
  frames.add_row({"tip", format_number(tip.p.x(), 9), format_number(tip.p.y(), 9),
                  format_number(tip.p.z(), 9)});
  frames.print(out, "  ");

  out << "\ntip rotation R\n";
  print_matrix(out, tip.R, {"x", "y", "z"}, {"x", "y", "z"});
  out << "\ntask Jacobian J_task (6 x " << robot.num_psi() << "): psi_dot -> [v; w]\n";
  print_matrix(out, J_task, {"vx", "vy", "vz", "wx", "wy", "wz"}, robot.psi_names());
  out << "\njoint Jacobian J_joint (" << robot.num_q() << " x " << robot.num_psi()
      << "): psi_dot -> q_dot\n";
  print_matrix(out, J_joint, robot.q_names(), robot.psi_names());
  out << "\ncentreline: " << shape.size() << " points (--json prints them)\n";
  return 0;
}

void setup_fk(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "fk", "Forward kinematics: tip pose, stage frames, task and joint Jacobians, q(psi)");
  auto opts = std::make_shared<FkOptions>();
  cmd->add_option("ROBOT", opts->robot, "Built-in preset name or path to a description file")
      ->required();
  cmd->add_option("--psi", opts->psi,
                  "Configuration v1,v2,... one value per coordinate (tendril robot show ROBOT "
                  "lists them); radians and metres")
      ->required();
  cmd->add_flag("--deg", opts->deg, "Angular coordinates of --psi in degrees (lengths stay m)");
  cmd->add_option("--contact", opts->contacts,
                  "SEGMENT:SIGMA, a contact on that segment at arc length SIGMA [m] (II.26-II.37); "
                  "repeatable");
  cmd->add_option("--samples", opts->samples, "Centreline points per segment (default 10)");
  cmd->add_flag("--json", opts->json, "Print JSON (INTERFACES.md)");
  ctx.on_run(cmd, [opts](Context& c) { return run_fk(c, *opts); });
}

const CommandRegistrar kFk("fk", setup_fk);

}  // namespace
}  // namespace tendril::cli
