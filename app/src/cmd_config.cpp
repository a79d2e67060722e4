// `ftsim config show`: the effective configuration as commented YAML.
#include "ftsim/app/cli.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT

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

}  // namespace ftsim::app
