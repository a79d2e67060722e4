#include "campaign_config.h"

#include <unistd.h>

#include <filesystem>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"

namespace ftsim::app {

campaign::CampaignInputs campaignInputs(const Config& c) {
  campaign::CampaignInputs in;
  in.params = c.campaign;
  in.run = runInputs(c);
  in.inject = c.inject;
  Config canonical = c;
  canonical.campaign.jobs = 0;
  in.config_text = dumpConfig(canonical);
  return in;
}

Config storedConfig(const campaign::Store& store) {
  const auto row = store.campaign();
  if (!row) throw InputError(store.path() + ": holds no campaign yet");
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() /
      ("ftsim-campaign-config-" + std::to_string(::getpid()) + ".yaml");
  writeFileAtomically(tmp.string(), row->config_text);
  struct Remove {
    std::filesystem::path p;
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remove{tmp};
  return loadConfig(tmp.string());
}

std::vector<std::string> architectureOrder(const Config& c) {
  std::vector<std::string> order = c.campaign.architectures;
  if (order.empty())
    for (const auto& a : c.throughput.architectures) order.push_back(a.name);
  return order;
}

}  // namespace ftsim::app
