# libFuzzer targets, one per file format pshield reads (scripts/fuzz.sh builds
# and runs them; docs/verification.md, "Fuzzing the readers"). Needs clang:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DPSHIELD_FUZZ=ON
# The libraries get coverage feedback and ASan/UBSan from pshield_warnings
# (cmake/PshieldWarnings.cmake); the CLI's readers (policies, explain, the
# performance evidence) are compiled into the targets that need them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PSHIELD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(PSHIELD_FUZZ_TARGETS)
function(pshield_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBRARIES" ${ARGN})
  set(target pshield_fuzz_${name})
  add_executable(${target} ${name}_fuzz.cpp ${F_SOURCES})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cli)
  target_compile_definitions(${target} PRIVATE PSHIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE pshield::models ${F_LIBRARIES} pshield_warnings)
  set(PSHIELD_FUZZ_TARGETS ${PSHIELD_FUZZ_TARGETS} ${target} PARENT_SCOPE)
endfunction()

pshield_add_fuzzer(scenario)
pshield_add_fuzzer(map)
pshield_add_fuzzer(scen)
pshield_add_fuzzer(floorplan LIBRARIES pshield::floorplan)
pshield_add_fuzzer(trace LIBRARIES pshield::render)
pshield_add_fuzzer(counterexample LIBRARIES pshield::render)
pshield_add_fuzzer(policy SOURCES ${PROJECT_SOURCE_DIR}/cli/policy.cpp LIBRARIES pshield::runtime pshield::verify)
pshield_add_fuzzer(certificate SOURCES ${PROJECT_SOURCE_DIR}/cli/performance.cpp LIBRARIES pshield::runtime pshield::verify)
pshield_add_fuzzer(explain SOURCES ${PROJECT_SOURCE_DIR}/cli/explain.cpp LIBRARIES CLI11::CLI11)
add_custom_target(pshield_fuzz DEPENDS ${PSHIELD_FUZZ_TARGETS})
