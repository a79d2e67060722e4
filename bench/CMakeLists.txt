# Benchmark programs: each lands in build/bin/ under its source's name and
# takes --json (JSON Lines). Speed goals are ratios against a peer measured in
# the same run, never wall-clock limits in tests.
#
# ftsim_bench(<name> DEPS ...) builds bench/<name>.cpp.
function(ftsim_bench name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  ftsim_target_defaults(${name})
  target_compile_definitions(${name} PRIVATE FTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# Benchmarks (one line each):
ftsim_bench(stereo_vs_opencv DEPS ftsim::vision opencv_calib3d opencv_imgcodecs opencv_imgproc)
ftsim_bench(world_render DEPS ftsim::world)
ftsim_bench(gestalt_cycle DEPS ftsim::nav ftsim::experiments benchmark::benchmark)
ftsim_bench(dispatch_overhead DEPS ftsim::experiments)
add_dependencies(dispatch_overhead ftsim-coproc)
ftsim_bench(campaign_rate DEPS ftsim::app ftsim::campaign spdlog::spdlog)
add_dependencies(campaign_rate ftsim-coproc-fi)
