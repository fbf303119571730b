// `tendril plant solve ROBOT (--q v,... | --psi v,...) [--deg] [--line-forces f,...]
// [--tip-wrench fx,fy,fz,mx,my,mz] [--obstacle SPEC ...] [--ideal] [--json]`: the plant's
// quasi-static equilibrium (docs/plant.md). --psi holds the actuators at q(Psi) of the
// controllers' kinematics; the plant itself never uses that model.

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/sim/environment.hpp"
#include "tendril/sim/statics.hpp"

namespace tendril::cli {
namespace {

struct PlantSolveOptions {
  std::string robot;
  std::string q, psi, line_forces, tip_wrench;
  std::vector<std::string> obstacles;
  bool deg = false, ideal = false, json = false;
};

// SPEC: kind:v1,v2,...[@stiffness]. sphere:x,y,z,r  cylinder:x,y,z,ax,ay,az,r
// plane:x,y,z,nx,ny,nz  tube:x,y,z,ax,ay,az,r,length (straight access tube, robot inside)
sim::Obstacle parse_obstacle(const std::string& spec, const model::Robot& robot) {
  const std::string flag = "--obstacle";
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    throw ArgError(flag, "'" + spec + "' is not KIND:values (e.g. sphere:x,y,z,radius)");
  }
  const std::string kind = spec.substr(0, colon);
  std::string rest = spec.substr(colon + 1);
  sim::Obstacle o;
  const auto at = rest.find('@');
  if (at != std::string::npos) {
    o.stiffness = parse_number(rest.substr(at + 1), flag);
    if (!(o.stiffness >= 0.0)) throw ArgError(flag, "stiffness after '@' must be >= 0");
    rest = rest.substr(0, at);
  }
  const std::vector<double> v = parse_list(rest, flag);
  auto need = [&](size_t n, const char* what) {
    if (v.size() != n) {
      throw ArgError(flag, kind + " needs " + std::to_string(n) + " values (" + what + "), got " +
                               std::to_string(v.size()));
    }
  };
  // Values are in the base frame; the plant works in the world frame.
  const Pose& X = robot.X_WB();
  if (kind == "sphere") {
    need(4, "x,y,z,radius");
    o.kind = sim::ObstacleKind::kSphere;
    o.center = X.transform(Vec3(v[0], v[1], v[2]));
    o.radius = v[3];
  } else if (kind == "cylinder") {
    need(7, "x,y,z,ax,ay,az,radius");
    o.kind = sim::ObstacleKind::kCylinder;
    o.center = X.transform(Vec3(v[0], v[1], v[2]));
    o.axis = X.R * Vec3(v[3], v[4], v[5]).normalized();
    o.radius = v[6];
  } else if (kind == "plane") {
    need(6, "x,y,z,nx,ny,nz");
    o.kind = sim::ObstacleKind::kPlane;
    o.center = X.transform(Vec3(v[0], v[1], v[2]));
    o.axis = X.R * Vec3(v[3], v[4], v[5]).normalized();
  } else if (kind == "tube") {
    need(8, "x,y,z,ax,ay,az,radius,length");
    o.kind = sim::ObstacleKind::kStraightTube;
    o.center = X.transform(Vec3(v[0], v[1], v[2]));
    o.axis = X.R * Vec3(v[3], v[4], v[5]).normalized();
    o.radius = v[6];
    o.length = v[7];
  } else {
    throw ArgError(flag, "unknown obstacle kind '" + kind + "' (sphere, cylinder, plane, tube)");
  }
  std::string why;
  if (!o.axis.allFinite()) throw ArgError(flag, "the axis of '" + spec + "' must be non-zero");
  if (!o.is_valid(&why)) throw ArgError(flag, why);
  return o;
}

int run_plant_solve(Context& ctx, const PlantSolveOptions& opts) {
  const model::Robot robot = load_robot_arg(opts.robot);
  if (opts.q.empty() == opts.psi.empty()) {
    throw ArgError("--q/--psi", "give exactly one of --q and --psi");
  }
  VecX q;
  if (!opts.q.empty()) {
    q = parse_vector(opts.q, "--q", robot.num_q(), "actuator positions");
  } else {
    const VecX psi = parse_psi(robot, opts.psi, opts.deg);
    kinematics::check_psi(robot, psi);
    kinematics::Workspace ws(robot);
    q = kinematics::inverse_position(robot, ws, psi);
  }
  sim::StaticsOptions so = opts.ideal ? sim::StaticsOptions::ideal() : sim::StaticsOptions{};
  sim::StaticsSolver solver(robot, so);
  sim::StaticsInput in = solver.make_input();
  in.q = q;
  if (!opts.line_forces.empty()) {
    in.force = parse_vector(opts.line_forces, "--line-forces", robot.num_q(), "actuator forces [N]");
    for (int a = 0; a < robot.num_q(); ++a) {
      if (robot.actuators()[static_cast<size_t>(a)].kind == model::ActuatorKind::kBackbone) {
        in.mode[static_cast<size_t>(a)] = sim::ActuatorMode::kForce;
      }
    }
  }
  if (!opts.tip_wrench.empty()) {
    const VecX w = parse_vector(opts.tip_wrench, "--tip-wrench", 6, "fx,fy,fz [N], mx,my,mz [N m]");
    in.tip_wrench_W.head<3>() = robot.X_WB().R * w.head<3>();
    in.tip_wrench_W.tail<3>() = robot.X_WB().R * w.tail<3>();
  }
  std::vector<sim::Obstacle> obstacles;
  for (const std::string& s : opts.obstacles) obstacles.push_back(parse_obstacle(s, robot));
  in.obstacles = &obstacles;
  const sim::StaticsResult& r = solver.solve_cold(in);

  VecX line_lengths = VecX::Zero(robot.num_q());
  for (int a = 0; a < robot.num_q(); ++a) {
    const model::Actuator& act = robot.actuators()[static_cast<size_t>(a)];
    line_lengths[a] = act.kind == model::ActuatorKind::kBackbone && !act.backbones.empty()
                          ? r.backbone_length[act.backbones.front()]
                          : r.actuator_position[a];
  }
  if (opts.json) {
    Json frames = Json::array();
    for (int i = 0; i < robot.num_stages(); ++i) {
      Json f = pose_json(r.X_stage[static_cast<size_t>(i)]);
      f["name"] = robot.stage(i).name + ".end";
      frames.push_back(f);
    }
    Json shape = Json::array();
    for (const Pose& X : r.nodes) shape.push_back(Json::array({number_json(X.p.x()), number_json(X.p.y()), number_json(X.p.z())}));
    Json contacts = Json::array();
    for (const sim::ContactResult& c : r.contacts) {
      contacts.push_back({{"segment", robot.stage(c.stage).name},
                          {"sigma", number_json(c.sigma)},
                          {"force", vector_json(c.force_W)}});
    }
    Json out{{"converged", r.converged},
             {"iterations", r.iterations},
             {"residual", number_json(r.residual)},
             {"tip", pose_json(r.tip)},
             {"frames", frames},
             {"shape", shape},
             {"line_forces", vector_json(r.actuator_force)},
             {"line_lengths", vector_json(line_lengths)},
             {"contacts", contacts}};
    print_json(ctx.out(), out);
  } else {
    std::ostream& out = ctx.out();
    out << "robot " << robot.name() << (opts.ideal ? " (ideal)" : "") << ": "
        << (r.converged ? "converged" : "NOT converged") << " in " << r.iterations
        << " iterations, residual " << format_number(r.residual, 3) << "\n";
    out << "tip p = [" << format_number(r.tip.p.x()) << ", " << format_number(r.tip.p.y()) << ", "
        << format_number(r.tip.p.z()) << "] m\n\n";
    Table t({"ACTUATOR", "POSITION [m]", "FORCE [N]", "LENGTH [m]"});
    for (int a = 0; a < robot.num_q(); ++a) {
      t.add_row({robot.q_names()[static_cast<size_t>(a)], format_number(r.actuator_position[a], 8),
                 format_number(r.actuator_force[a], 8), format_number(line_lengths[a], 8)});
    }
    t.print(out, "  ");
    for (const sim::ContactResult& c : r.contacts) {
      out << "contact on " << robot.stage(c.stage).name << " at sigma " << format_number(c.sigma)
          << " m, force [" << format_number(c.force_W.x()) << ", " << format_number(c.force_W.y())
          << ", " << format_number(c.force_W.z()) << "] N\n";
    }
  }
  return r.converged ? 0 : 1;
}

void setup_plant(CLI::App& app, Context& ctx) {
  auto* plant = app.add_subcommand("plant", "The simulated robot (mechanics-based plant)");
  plant->require_subcommand(1);
  auto* cmd = plant->add_subcommand("solve", "Quasi-static equilibrium of the plant");
  auto opts = std::make_shared<PlantSolveOptions>();
  cmd->add_option("ROBOT", opts->robot, "Built-in preset name or robot description file")->required();
  cmd->add_option("--q", opts->q, "Actuator positions v1,v2,... [m] (one per actuator)");
  cmd->add_option("--psi", opts->psi, "Configuration: hold the actuators at q(Psi)");
  cmd->add_flag("--deg", opts->deg, "Angular coordinates of --psi in degrees");
  cmd->add_option("--line-forces", opts->line_forces,
                  "Force mode: backbone actuator forces f1,f2,... [N], tension positive");
  cmd->add_option("--tip-wrench", opts->tip_wrench,
                  "Wrench fx,fy,fz,mx,my,mz [N, N m] at the last end disk, base frame");
  cmd->add_option("--obstacle", opts->obstacles,
                  "sphere:x,y,z,r | cylinder:x,y,z,ax,ay,az,r | plane:x,y,z,nx,ny,nz | "
                  "tube:x,y,z,ax,ay,az,r,length, optional @stiffness [N/m] (base frame)");
  cmd->add_flag("--ideal", opts->ideal,
                "No line compliance, backlash, friction or gravity; axially rigid backbones");
  cmd->add_flag("--json", opts->json, "Print JSON");
  ctx.on_run(cmd, [opts](Context& c) { return run_plant_solve(c, *opts); });
}

const CommandRegistrar kPlant("plant", setup_plant);

}  // namespace
}  // namespace tendril::cli
