# The fuzz targets, one per file format pshield reads, and what each is built
# from: the one list that the libFuzzer build (tests/fuzz/CMakeLists.txt,
# scripts/fuzz.sh) and the test suite's seed replays (tests/CMakeLists.txt,
# fuzz.replay.*) both build.

# pshield_fuzz_executable(TARGET NAME [SOURCES ...] [LIBRARIES ...]): an
# executable of the target NAME_fuzz.cpp with what it reads through; the
# caller adds the driver (libFuzzer, or the replay main).
function(pshield_fuzz_executable target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${target} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${name}_fuzz.cpp ${F_SOURCES})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR} ${PROJECT_SOURCE_DIR}/cli)
  target_compile_definitions(${target} PRIVATE PSHIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE pshield::models ${F_LIBRARIES} pshield_warnings)
endfunction()

# pshield_fuzz_targets(CALLBACK): calls CALLBACK(NAME [SOURCES ...]
# [LIBRARIES ...]) once per target.
macro(pshield_fuzz_targets callback)
  cmake_language(CALL ${callback} scenario)
  cmake_language(CALL ${callback} map)
  cmake_language(CALL ${callback} scen)
  cmake_language(CALL ${callback} floorplan LIBRARIES pshield::floorplan)
  cmake_language(CALL ${callback} trace LIBRARIES pshield::render)
  cmake_language(CALL ${callback} counterexample LIBRARIES pshield::render)
  cmake_language(CALL ${callback} policy SOURCES ${PROJECT_SOURCE_DIR}/cli/policy.cpp LIBRARIES pshield::runtime
                 pshield::verify)
  cmake_language(CALL ${callback} certificate SOURCES ${PROJECT_SOURCE_DIR}/cli/performance.cpp LIBRARIES
                 pshield::runtime pshield::verify)
  cmake_language(CALL ${callback} explain SOURCES ${PROJECT_SOURCE_DIR}/cli/explain.cpp LIBRARIES CLI11::CLI11
                 pshield::verify)
endmacro()
