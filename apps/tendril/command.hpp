#pragma once
// Subcommands of the `tendril` command register themselves: each apps/tendril/cmd_<name>.cpp
// defines one CommandRegistrar, so adding a command edits no shared file.
//
//   namespace {
//   void setup_hello(CLI::App& app, tendril::cli::Context& ctx) {
//     auto* cmd = app.add_subcommand("hello", "Print a greeting");
//     auto opts = std::make_shared<HelloOptions>();
//     cmd->add_option("--name", opts->name, "Who to greet");
//     ctx.on_run(cmd, [opts](tendril::cli::Context& c) { c.out() << opts->name << "\n"; return 0;
//     });
//   }
//   const tendril::cli::CommandRegistrar kHello("hello", setup_hello);
//   }  // namespace
//
// An action runs after the whole command line has been parsed and validated. It returns the
// exit status (0 on success) and reports problems by throwing: tendril::InputError for bad
// input (exit 2), any other std::exception for a failed run (exit 1). main.cpp prints them as
// one line `tendril: error: <what> (<where>)`.

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace tendril::cli {

class Context;

/// What a chosen (sub)command does; returns the exit status.
using Action = std::function<int(Context&)>;

/// Shared state of one `tendril` invocation: output streams and the actions of the
/// registered (sub)commands.
class Context {
 public:
  Context(std::ostream& out, std::ostream& err) : out_(&out), err_(&err) {}

  /// Standard output (results, JSON).
  std::ostream& out() { return *out_; }
  /// Standard error (progress, warnings; errors are printed by main).
  std::ostream& err() { return *err_; }

  /// Runs `action` when `command` is the deepest subcommand given on the command line.
  void on_run(const CLI::App* command, Action action) { actions_[command] = std::move(action); }

  /// The action registered for `command`, or nullptr.
  const Action* action_for(const CLI::App* command) const {
    auto it = actions_.find(command);
    return it == actions_.end() ? nullptr : &it->second;
  }

 private:
  std::ostream* out_;
  std::ostream* err_;
  std::map<const CLI::App*, Action> actions_;
};

/// Adds one top-level command (and its subcommands) to the root app.
using SetupFn = void (*)(CLI::App& app, Context& ctx);

struct CommandEntry {
  const char* name;
  SetupFn setup;
};

/// Every registered command, in registration order (main sorts them by name).
std::vector<CommandEntry>& command_registry();

/// Registers a command at static-initialisation time; define one per cmd_<name>.cpp.
struct CommandRegistrar {
  CommandRegistrar(const char* name, SetupFn setup) { command_registry().push_back({name, setup}); }
};

}  // namespace tendril::cli
