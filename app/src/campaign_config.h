// The configuration a campaign runs on and the one its database holds:
// shared by `ftsim campaign` (cmd_campaign.cpp, which defines them) and
// `ftsim report`.
#pragma once

#include <string>
#include <vector>

#include "ftsim/app/config.h"
#include "ftsim/campaign/campaign.h"
#include "ftsim/campaign/store.h"

namespace ftsim::app {

/// What a campaign runs on, from the whole-program configuration; its text
/// (stored and digested) leaves out how many processes run it.
campaign::CampaignInputs campaignInputs(const Config& c);

/// The configuration stored with the campaign of `store`, loaded again.
/// Throws InputError naming the database when it holds no campaign yet.
Config storedConfig(const campaign::Store& store);

/// The architectures of a campaign in the order its reports list them.
std::vector<std::string> architectureOrder(const Config& c);

}  // namespace ftsim::app
