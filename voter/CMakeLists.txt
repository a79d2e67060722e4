# ftsim::voter — pure comparison and voting over replica results: digests
# (XXH3-128), tolerant field comparison, majority of N. Depends on no other
# ftsim module.
ftsim_library(voter
  SOURCES src/vote.cpp
  PRIVATE_DEPS PkgConfig::XXHASH)
