# Per-target build settings: warnings as errors and, when FTSIM_SANITIZE is on,
# ASan + UBSan. Applied target by target so nothing leaks into global flags.
function(ftsim_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  # GCC 12 reports false -Wrestrict errors inside libstdc++ for
  # `"literal" + std::string&&` at -O2/-O3 (GCC bug 105329, fixed in GCC 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(FTSIM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
                                             -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    # GCC documents that sanitizer instrumentation makes -Wmaybe-uninitialized
    # report false positives (seen in libstdc++ <regex> and <functional>).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
endfunction()

# ftsim_library(<folder> SOURCES ... DEPS ...): the library of one top-level
# folder, named ftsim_<folder> with the alias ftsim::<folder>; public headers
# under <folder>/include/ftsim/<folder>/.
function(ftsim_library folder)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(ftsim_${folder} STATIC ${ARG_SOURCES})
  add_library(ftsim::${folder} ALIAS ftsim_${folder})
  target_include_directories(ftsim_${folder} PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(ftsim_${folder} PUBLIC ${ARG_PUBLIC_DEPS}
                                        PRIVATE ${ARG_PRIVATE_DEPS})
  ftsim_target_defaults(ftsim_${folder})
  # Sanitized libraries must pass the runtime on to whoever links them.
  if(FTSIM_SANITIZE)
    target_link_options(ftsim_${folder} INTERFACE -fsanitize=address,undefined)
  endif()
endfunction()

# ftsim_test(<name> SOURCES ... DEPS ...): one GoogleTest binary registered
# with CTest test by test (gtest_discover_tests), run from the source root so
# tests can use data/ paths like the CLI does.
function(ftsim_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  ftsim_target_defaults(${name})
  target_compile_definitions(${name} PRIVATE
    FTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FTSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60)
endfunction()
