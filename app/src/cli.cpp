#include "ftsim/app/cli.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <set>

#include "ftsim/base/errors.h"
#include "ftsim/base/params.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

constexpr const char* kVersion = "0.1.0";

std::vector<std::string> commandNames(const std::vector<CommandSpec>& cmds) {
  std::vector<std::string> names;
  for (const auto& c : cmds) names.push_back(c.name);
  return names;
}

void printTopHelp(const std::vector<CommandSpec>& cmds, std::ostream& out) {
  out << "ftsim " << kVersion
      << " — a fault-tolerant rover computer simulator\n\n"
         "Usage: ftsim <command> [options]\n"
         "       ftsim <command> --help    options of one command, with defaults\n"
         "       ftsim --version\n\nCommands:\n";
  std::size_t width = 0;
  for (const auto& c : cmds) width = std::max(width, c.name.size());
  for (const auto& c : cmds)
    out << "  " << c.name << std::string(width + 3 - c.name.size(), ' ') << c.summary << "\n";
  out << "\nExit codes: 0 success, 1 runtime failure, 2 usage or config error.\n";
}

po::options_description commandOptions(const CommandSpec& spec) {
  po::options_description desc("Options");
  if (spec.options) spec.options(desc);
  po::options_description common("Common options");
  auto add = common.add_options();
  if (spec.uses_config) {
    add("config", po::value<std::string>()->value_name("FILE"),
        "YAML configuration (default: none — the compiled-in defaults, which "
        "configs/default.yaml restates)");
    add("set", po::value<std::vector<std::string>>()->composing()->value_name("KEY=VALUE"),
        "override one config value, e.g. --set camera-check.grid-step=8 (repeatable; default: "
        "none)");
  }
  if (spec.has_json) add("json", po::bool_switch(), "print JSON Lines instead of a table");
  add("log-level", po::value<std::string>()->default_value("info")->value_name("LEVEL"),
      "trace, debug, info, warn, error or off (logs go to stderr)");
  add("help,h", po::bool_switch(), "show this help and exit");
  desc.add(common);
  return desc;
}

std::vector<std::string> longOptionNames(const po::options_description& desc) {
  std::vector<std::string> names;
  for (const auto& o : desc.options()) names.push_back("--" + o->long_name());
  return names;
}

void setLogLevel(const std::string& level) {
  static const std::map<std::string, spdlog::level::level_enum> kLevels = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug},
      {"info", spdlog::level::info},   {"warn", spdlog::level::warn},
      {"error", spdlog::level::err},   {"off", spdlog::level::off}};
  const auto it = kLevels.find(level);
  if (it == kLevels.end())
    throw UsageError("--log-level '" + level +
                     "': expected trace, debug, info, warn, error or off");
  spdlog::set_level(it->second);
}

void initLogging() {
  static bool done = false;
  if (done) return;
  done = true;
  auto logger = spdlog::stderr_color_mt("ftsim");
  logger->set_pattern("ftsim: [%l] %v");
  spdlog::set_default_logger(logger);
}

int runCommand(const CommandSpec& spec, const std::vector<std::string>& rest, std::ostream& out,
               std::ostream& err) {
  const po::options_description desc = commandOptions(spec);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(rest).options(desc).run(), vm);
    // --help works without the command's required options.
    if (!vm["help"].as<bool>()) po::notify(vm);
  } catch (const po::unknown_option& e) {
    std::string opt = e.get_option_name();
    const std::string near = nearestSpelling(opt, longOptionNames(desc));
    throw UsageError("unknown option '" + opt + "'" +
                     (near.empty() ? "" : "; did you mean '" + near + "'?") + " (see ftsim " +
                     spec.name + " --help)");
  } catch (const po::error& e) {
    throw UsageError(std::string(e.what()) + " (see ftsim " + spec.name + " --help)");
  }
  if (vm["help"].as<bool>()) {
    out << "Usage: ftsim " << spec.name << " " << (spec.usage.empty() ? "[options]" : spec.usage)
        << "\n"
        << spec.summary << "\n\n"
        << desc << "\n";
    return kExitOk;
  }
  setLogLevel(vm["log-level"].as<std::string>());

  Config config;
  if (spec.uses_config) {
    std::optional<std::string> path;
    if (vm.count("config")) path = vm["config"].as<std::string>();
    std::vector<std::string> sets;
    if (vm.count("set")) sets = vm["set"].as<std::vector<std::string>>();
    config = loadConfig(path, sets);
  }
  const bool json = spec.has_json && vm["json"].as<bool>();
  (void)err;
  return spec.run(CommandContext{vm, config, out, json});
}

}  // namespace

std::vector<CommandSpec> allCommands() {
  std::vector<CommandSpec> all;
  for (auto group : {cameraCommands(), configCommands(), stereoCommands(), worldCommands(),
                     traverseCommands(), calibrateCommands(), throughputCommands(),
                     injectCommands(), campaignCommands(), reportCommands()})
    for (auto& c : group) all.push_back(std::move(c));
  return all;
}

int runCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  initLogging();
  const std::vector<CommandSpec> cmds = allCommands();
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      printTopHelp(cmds, out);
      return args.empty() ? kExitUsage : kExitOk;
    }
    if (args[0] == "--version") {
      out << "ftsim " << kVersion << "\n";
      return kExitOk;
    }
    // Longest match: a two-word command ("camera project") before a group.
    const CommandSpec* spec = nullptr;
    std::size_t used = 0;
    for (const auto& c : cmds) {
      if (args.size() >= 2 && c.name == args[0] + " " + args[1]) {
        spec = &c;
        used = 2;
      }
    }
    if (!spec)
      for (const auto& c : cmds)
        if (c.name == args[0]) {
          spec = &c;
          used = 1;
        }
    if (!spec) {
      // A group name alone ("camera") or a misspelling.
      std::vector<std::string> sub;
      for (const auto& c : cmds)
        if (c.name.rfind(args[0] + " ", 0) == 0) sub.push_back(c.name);
      if (!sub.empty()) {
        std::string given = args.size() >= 2 && args[1][0] != '-' ? args[0] + " " + args[1] : "";
        std::string msg = given.empty() ? "'" + args[0] + "' needs a subcommand"
                                        : "unknown command '" + given + "'";
        const std::string near = given.empty() ? "" : nearestSpelling(given, sub);
        if (!near.empty()) {
          msg += "; did you mean '" + near + "'?";
        } else {
          msg += "; one of:";
          for (const auto& s : sub) msg += " '" + s + "'";
        }
        throw UsageError(msg);
      }
      std::vector<std::string> words = commandNames(cmds);
      for (const auto& c : cmds) words.push_back(c.name.substr(0, c.name.find(' ')));
      std::string near = nearestSpelling(args[0], words);
      throw UsageError("unknown command '" + args[0] + "'" +
                       (near.empty() ? "" : "; did you mean '" + near + "'?") +
                       " (see ftsim --help)");
    }
    const std::vector<std::string> rest(args.begin() + static_cast<long>(used), args.end());
    return runCommand(*spec, rest, out, err);
  } catch (const UsageError& e) {
    err << "ftsim: " << e.what() << "\n";
    return kExitUsage;
  } catch (const ConfigError& e) {
    err << "ftsim: config error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const InputError& e) {
    err << "ftsim: bad input: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "ftsim: failed: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace ftsim::app
