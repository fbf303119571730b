// The `tendril` command: parses the command line with the registered subcommands
// (command.hpp) and turns exceptions into one `tendril: error: <what> (<where>)` line.

#include <algorithm>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "cli_util.hpp"
#include "command.hpp"

#ifndef TENDRIL_VERSION
#define TENDRIL_VERSION "unknown"
#endif

namespace tendril::cli {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

namespace {

constexpr int kExitRunFailure = 1;
constexpr int kExitBadInput = 2;

/// The deepest subcommand parsed so far, e.g. "robot show" -> the "show" app.
CLI::App* chosen_command(CLI::App& app) {
  CLI::App* current = &app;
  for (;;) {
    const auto subs = current->get_subcommands();
    if (subs.empty()) return current;
    current = subs.front();
  }
}

/// "tendril robot show" for the chosen command.
std::string command_path(const CLI::App* command) {
  std::string path;
  for (const CLI::App* a = command; a != nullptr; a = a->get_parent()) {
    path = path.empty() ? a->get_name() : a->get_name() + " " + path;
  }
  return path;
}

void print_error(const std::string& line) { std::cerr << "tendril: error: " << line << '\n'; }

int run(int argc, char** argv) {
  Context ctx(std::cout, std::cerr);
  CLI::App app{
      "Tendril: control, sensing and telemanipulation of multi-backbone continuum robots.\n"
      "Run 'tendril COMMAND --help' for the options of a command.",
      "tendril"};
  app.set_version_flag("--version", std::string("tendril ") + TENDRIL_VERSION);
  app.require_subcommand(1);

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const CommandEntry& a, const CommandEntry& b) {
    return std::strcmp(a.name, b.name) < 0;
  });
  for (const CommandEntry& entry : registry) entry.setup(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) { return app.exit(e); } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) { return app.exit(e); } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const CLI::App* command = chosen_command(app);
    const std::vector<std::string> rest = command->remaining();
    if (!rest.empty() && command->get_subcommands().empty() &&
        command->get_require_subcommand_min() > 0) {
      print_error("unknown command '" + rest.front() + "' (" + command_path(command) + "; see '" +
                  command_path(command) + " --help')");
      return kExitBadInput;
    }
    std::string what = e.what();
    if (what.empty()) what = e.get_name();
    print_error(what + " (" + command_path(command) + "; see '" + command_path(command) +
                " --help')");
    return kExitBadInput;
  }

  CLI::App* command = chosen_command(app);
  const std::string where = command_path(command);
  const Action* action = ctx.action_for(command);
  if (action == nullptr) {
    print_error("a subcommand is required (" + where + "; see '" + where + " --help')");
    return kExitBadInput;
  }
  try {
    return (*action)(ctx);
  } catch (const InputError& e) {
    std::cout.flush();
    print_error(error_line(e, where));
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cout.flush();
    print_error(error_line(e, where));
    return kExitRunFailure;
  }
}

}  // namespace
}  // namespace tendril::cli

int main(int argc, char** argv) {
  try {
    return tendril::cli::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "tendril: error: " << e.what() << " (tendril)\n";
    return 1;
  }
}
