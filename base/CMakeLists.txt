# ftsim::base — header-only foundations every library may use: invariant
# checks (a bug aborts) and the parameter-struct conventions (a bad value is a
# ParamError naming its key). No third-party dependencies.
add_library(ftsim_base INTERFACE)
add_library(ftsim::base ALIAS ftsim_base)
target_include_directories(ftsim_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
