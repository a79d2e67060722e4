ftsim_test(test_campaign_stats SOURCES test_stats.cpp DEPS ftsim::campaign)
ftsim_test(test_campaign_store SOURCES test_store.cpp DEPS ftsim::campaign SQLite::SQLite3)
