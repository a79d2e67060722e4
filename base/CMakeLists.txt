# ftsim::base — foundations every library may use: invariant checks (a bug
# aborts), the parameter-struct conventions (a bad value is a ParamError naming
# its key), their YAML binding (load, dump, help), JSON output helpers, file
# I/O that never leaves a half-written file, and the seeded random source every
# random choice flows from. Depends on no other ftsim library.
ftsim_library(base
  SOURCES
    src/param_yaml.cpp
    src/random.cpp
  PUBLIC_DEPS yaml-cpp)
