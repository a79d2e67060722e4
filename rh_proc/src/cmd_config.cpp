// `ftsim config show`: the effective configuration as commented YAML.
#include "ftsim/rh_proc/cli.h"

namespace ftsim::rh_proc {

std::vector<CommandSpec> configCommands() {
  return {
      {"config show", "print the effective configuration (defaults, file, --set) as commented YAML",
       "[--config FILE] [--set KEY=VALUE ...]", nullptr,
       [](const CommandContext& ctx) {
         ctx.out << dumpConfig(ctx.config);
         return kExitOk;
       },
       true},
  };
}

}  // namespace ftsim::rh_proc
