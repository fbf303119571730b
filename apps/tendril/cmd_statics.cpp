// `tendril statics ROBOT --psi ... [--deg] [--wrench fx,fy,fz,mx,my,mz] [--json]`: elastic
// energy, its gradient and Hessian, actuation forces (V.11), compensation (V.12) and the
// configuration-space stiffness (V.44) at a configuration (docs/statics.md).

#include <memory>
#include <ostream>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/energy.hpp"

namespace tendril::cli {
namespace {

struct StaticsOptions {
  std::string robot;
  std::string psi;
  bool deg = false;
  std::string wrench;
  bool json = false;
};

int run_statics(Context& ctx, const StaticsOptions& opts) {
  const model::Robot robot = load_robot_arg(opts.robot);
  const VecX psi = parse_psi(robot, opts.psi, opts.deg);
  kinematics::check_psi(robot, psi);
  Vec6 w = Vec6::Zero();
  if (!opts.wrench.empty()) {
    w = parse_vector(opts.wrench, "--wrench", 6, "fx,fy,fz [N], mx,my,mz [N m] at the tip, base frame");
  }
  statics::StaticsWorkspace sws(robot);
  const statics::CompensationOptions comp;
  const VecX none(0);
  // Each call recomputes grad U, H_psi and tau at (psi, w); copy what is printed.
  const VecX epsilon = statics::compensation(robot, sws, psi, w, none, comp);
  const MatX K_psi = statics::configuration_stiffness(robot, sws, psi, w);
  const VecX& tau = sws.tau;

  if (opts.json) {
    Json out{{"energy", number_json(sws.energy)},
             {"grad_U", vector_json(sws.grad_U)},
             {"hessian_U", matrix_json(sws.hessian_U)},
             {"tau", vector_json(tau)},
             {"epsilon", vector_json(epsilon)},
             {"K_psi", matrix_json(K_psi)}};
    print_json(ctx.out(), out);
    return 0;
  }

  std::ostream& out = ctx.out();
  out << "robot " << robot.name() << ", tip wrench [" << format_number(w[0]) << ", "
      << format_number(w[1]) << ", " << format_number(w[2]) << "] N, [" << format_number(w[3])
      << ", " << format_number(w[4]) << ", " << format_number(w[5]) << "] N m (base frame)\n\n";
  out << "elastic energy U = " << format_number(sws.energy, 10) << " J\n\n";
  out << "gradient of U [N m per rad; N per m]\n";
  Table g({"COORDINATE", "dU/dpsi"});
  for (int i = 0; i < robot.num_psi(); ++i) {
    g.add_row({robot.psi_names()[static_cast<size_t>(i)], format_number(sws.grad_U[i], 10)});
  }
  g.print(out, "  ");
  out << "\nactuation forces tau (push positive) and compensation epsilon\n";
  Table t({"ACTUATOR", "TAU [N]", "EPSILON [m]"});
  for (int a = 0; a < robot.num_q(); ++a) {
    t.add_row({robot.q_names()[static_cast<size_t>(a)], format_number(tau[a], 10),
               format_number(epsilon[a], 10)});
  }
  t.print(out, "  ");
  if (sws.used_fallback) {
    out << "  (J_joint is rank deficient here: tau is the least-squares solution)\n";
  }
  out << "\nHessian of U\n";
  print_matrix(out, sws.hessian_U, robot.psi_names(), robot.psi_names());
  out << "\nconfiguration-space stiffness K_psi (backbone actuators locked)\n";
  print_matrix(out, K_psi, robot.psi_names(), robot.psi_names());
  return 0;
}

void setup_statics(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "statics", "Elastic energy, its gradient and Hessian, actuation forces, compensation and "
                 "configuration-space stiffness at a configuration");
  auto opts = std::make_shared<StaticsOptions>();
  cmd->add_option("ROBOT", opts->robot, "Built-in preset name or robot description file")->required();
  cmd->add_option("--psi", opts->psi, "Configuration v1,v2,... (one per coordinate)")->required();
  cmd->add_flag("--deg", opts->deg, "Angular coordinates of --psi in degrees");
  cmd->add_option("--wrench", opts->wrench,
                  "Tip wrench fx,fy,fz,mx,my,mz [N, N m] in the base frame (default zero)");
  cmd->add_flag("--json", opts->json, "Print JSON");
  ctx.on_run(cmd, [opts](Context& c) { return run_statics(c, *opts); });
}

const CommandRegistrar kStatics("statics", setup_statics);

}  // namespace
}  // namespace tendril::cli
