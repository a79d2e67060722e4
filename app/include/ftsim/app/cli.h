// The `ftsim` command line: `ftsim <command> [subcommand] [options]`.
//
// Each command is a CommandSpec: its name (one or two words), a one-line
// summary for `ftsim --help`, its options (Boost.program_options, each with its
// default) and a handler. The dispatcher adds the common options, parses,
// suggests the nearest spelling for unknown commands and options, sets the log
// level, loads the configuration for commands that use one, and maps failures
// to exit codes: 0 success, 1 runtime failure, 2 usage or config error.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "ftsim/app/config.h"

namespace ftsim::app {

namespace po = boost::program_options;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

/// Bad command-line usage: printed once, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a command handler gets: its parsed options and, for commands that
/// take --config/--set, the loaded and validated configuration.
struct CommandContext {
  const po::variables_map& vm;
  const Config& config;
  std::ostream& out;
  bool json = false;  ///< --json: print JSON Lines instead of tables
};

struct CommandSpec {
  std::string name;     ///< "stereo", "camera project"
  std::string summary;  ///< one line for `ftsim --help`
  std::string usage;    ///< what follows the name in the usage line, e.g. "[options] < points.txt"
  std::function<void(po::options_description&)> options;
  std::function<int(const CommandContext&)> run;
  bool uses_config = false;  ///< accepts --config FILE and --set key=value
  bool has_json = false;     ///< accepts --json
};

/// Every command of ftsim, in the order `ftsim --help` lists them.
std::vector<CommandSpec> allCommands();

/// Runs the CLI on argv; returns the exit code. Writes results to `out` and
/// diagnostics to `err`.
int runCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Command groups (one file each under rh_proc/src/).
std::vector<CommandSpec> cameraCommands();
std::vector<CommandSpec> configCommands();
std::vector<CommandSpec> stereoCommands();
std::vector<CommandSpec> worldCommands();
std::vector<CommandSpec> traverseCommands();
std::vector<CommandSpec> calibrateCommands();
std::vector<CommandSpec> throughputCommands();
std::vector<CommandSpec> injectCommands();
std::vector<CommandSpec> campaignCommands();
std::vector<CommandSpec> reportCommands();

}  // namespace ftsim::app
