ftsim_test(test_voter SOURCES test_vote.cpp DEPS ftsim::voter)
