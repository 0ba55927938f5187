include(GoogleTest)

# Tests that need the MovingAI maps find them through PSHIELD_MAP_PATH, as
# users do; it points at the maps that ship in data/movingai, so a fresh
# clone runs every test.
set(PSHIELD_TEST_MAP_PATH "${PROJECT_SOURCE_DIR}/data/movingai" CACHE STRING "PSHIELD_MAP_PATH for the tests")
string(REPLACE ":" ";" _test_map_dirs "${PSHIELD_TEST_MAP_PATH}")
list(GET _test_map_dirs 0 _test_map_dir)
if(NOT EXISTS "${_test_map_dir}/empty-8-8.map")
  message(FATAL_ERROR "PSHIELD_TEST_MAP_PATH (${PSHIELD_TEST_MAP_PATH}) does not start with a folder of MovingAI maps; "
                      "the repository's are in ${PROJECT_SOURCE_DIR}/data/movingai")
endif()
if(NOT PSHIELD_TEST_MAP_PATH STREQUAL "${PROJECT_SOURCE_DIR}/data/movingai")
  # A build folder configured before the maps shipped keeps its old value.
  message(WARNING "The tests read their maps from ${PSHIELD_TEST_MAP_PATH}, not from the repository's data/movingai; "
                  "pass -DPSHIELD_TEST_MAP_PATH=${PROJECT_SOURCE_DIR}/data/movingai to test what ships")
endif()

configure_file(test_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/pshield_test_config.hpp @ONLY)

# pshield_test_binary(NAME LIBRARY SOURCES...): a GoogleTest + RapidCheck
# binary of one folder's tests, linked against that folder's library.
function(pshield_test_binary name library)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${library} rapidcheck_gtest rapidcheck GTest::gtest_main pshield_warnings)
endfunction()

pshield_test_binary(pshield_models_tests pshield::models
  models/grid_test.cpp
  models/motion_test.cpp
  models/movingai_test.cpp
  models/scenario_io_test.cpp
  models/bad_input_test.cpp
  models/roundtrip_prop.cpp
  models/text_view_test.cpp
  models/input_file_test.cpp
  models/assert_test.cpp)
pshield_test_binary(pshield_synth_tests pshield::synth
  synth/reach_test.cpp)
pshield_test_binary(pshield_runtime_tests pshield::runtime
  runtime/ours_test.cpp
  runtime/pretrain_test.cpp
  runtime/simulator_test.cpp
  runtime/static_shield_test.cpp)
pshield_test_binary(pshield_floorplan_tests pshield::floorplan
  floorplan/floorplan_test.cpp)
pshield_test_binary(pshield_verify_tests pshield::verify
  verify/certificate_test.cpp
  verify/compositional_test.cpp
  verify/precedence_test.cpp
  verify/exhaustive_test.cpp
  verify/mutation_test.cpp
  verify/parked_test.cpp
  verify/optimal_test.cpp
  verify/verify_prop.cpp
  verify/winning_graph_test.cpp)
pshield_test_binary(pshield_render_tests pshield::render
  render/render_test.cpp)
# The CLI's header-only helpers (its number formatter).
pshield_test_binary(pshield_cli_tests nlohmann_json::nlohmann_json
  cli/format_test.cpp)
target_include_directories(pshield_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/cli)
target_compile_features(pshield_cli_tests PRIVATE cxx_std_20)

foreach(binary pshield_models_tests pshield_synth_tests pshield_verify_tests pshield_render_tests pshield_floorplan_tests
               pshield_cli_tests)
  gtest_discover_tests(${binary} PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}"
                       DISCOVERY_TIMEOUT 60)
endforeach()
# One CTest test for the whole runtime binary: its coverage check reads what
# the property before it counted.
add_test(NAME runtime.simulator COMMAND pshield_runtime_tests)
set_tests_properties(runtime.simulator PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

add_test(NAME cli.end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.end_to_end PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

# The README's commands in order, as a new user runs them: a walkthrough of
# the Release tool (minutes of training and sweeps). The sanitizer build
# runs every other test, whose commands cover the same code paths, but not
# this one: under AddressSanitizer it alone would take most of CI's time.
if(NOT PSHIELD_SANITIZE)
  add_test(NAME docs.readme
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.readme PROPERTIES TIMEOUT 1800)
endif()
add_test(NAME cli.install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_test.sh ${CMAKE_BINARY_DIR})
add_test(NAME cli.version COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/version_test.sh $<TARGET_FILE:pshield>
                                  ${PROJECT_SOURCE_DIR})
add_test(NAME docs.tutorial
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/tutorial_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.tutorial PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

# The shell commands of the other pages of docs/, in order, as written, from a
# scratch checkout (tests/docs/doc_commands_test.py), one test per page. A
# block marked `<!-- docs-test: long (...) -->` is only checked there (its
# subcommands, options and files); docs.commands_long.<page> (label long,
# which scripts/test.sh leaves out) runs it too. docs.commands.fences: every
# fence of every page is tagged and every page with commands is run by a
# test; docs.commands.self_test: the checker fails on broken pages.
set(_doc_pages benchmarks examples render reproduction verification)
set(_doc_pages_long benchmarks reproduction)
set(_doc_test ${CMAKE_CURRENT_SOURCE_DIR}/docs/doc_commands_test.py --build ${CMAKE_BINARY_DIR} --src ${PROJECT_SOURCE_DIR})
set(_doc_env "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
set(_doc_covered README.md docs/tutorial.md docs/python.md)
foreach(page ${_doc_pages})
  add_test(NAME docs.commands.${page} COMMAND ${Python3_EXECUTABLE} ${_doc_test} docs/${page}.md)
  set_tests_properties(docs.commands.${page} PROPERTIES TIMEOUT 300 ENVIRONMENT "${_doc_env}")
  list(APPEND _doc_covered docs/${page}.md)
endforeach()
foreach(page ${_doc_pages_long})
  add_test(NAME docs.commands_long.${page} COMMAND ${Python3_EXECUTABLE} ${_doc_test} --long docs/${page}.md)
  set_tests_properties(docs.commands_long.${page} PROPERTIES LABELS long TIMEOUT 7200 ENVIRONMENT "${_doc_env}")
endforeach()
file(GLOB _doc_all CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/docs/*.md ${PROJECT_SOURCE_DIR}/docs/formats/*.md)
string(REPLACE ";" "," _doc_covered_list "${_doc_covered}")
add_test(NAME docs.commands.fences COMMAND ${Python3_EXECUTABLE} ${_doc_test} --fences --covered ${_doc_covered_list}
                                           README.md ${_doc_all})
add_test(NAME docs.commands.self_test COMMAND ${Python3_EXECUTABLE} ${_doc_test} --self-test)
set_tests_properties(docs.commands.self_test PROPERTIES TIMEOUT 300 ENVIRONMENT "${_doc_env}")

add_test(NAME spin.crosscheck
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/spin/spin_crosscheck.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
# Under the sanitizers on a loaded 2-core machine it ran past ctest's default 600 s.
set_tests_properties(spin.crosscheck PROPERTIES TIMEOUT 1200)

add_test(NAME schema.scenario_examples
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schema.py ${PROJECT_SOURCE_DIR})

# The independent checker (tools/pshield-check.py, Python standard library
# only) agrees with certify on every small scenario of the suite and rejects
# forged certificates and bad input.
add_test(NAME tools.independent_checker
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/checker_test.py $<TARGET_FILE:pshield>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.independent_checker PROPERTIES TIMEOUT 900
                     ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

# pshield render end to end: the SVG parses as XML and agrees with the trace,
# bad input exits 2; and the replay page in headless Chromium (skipped,
# saying so, when chromium is not installed). Text in a PNG goes through
# fontconfig, which never frees its caches: LeakSanitizer is told so.
set(_render_env "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}"
                "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
add_test(NAME render.cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/render_cli_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(render.cli PROPERTIES ENVIRONMENT "${_render_env}")
add_test(NAME render.replay_chromium
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/render/replay_test.py $<TARGET_FILE:pshield>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/render-replay.png)
set_tests_properties(render.replay_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 ENVIRONMENT "${_render_env}")

# scripts/fetch-maps.sh against a fake local server and an unreachable one.
add_test(NAME scripts.fetch_maps COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fetch_maps_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts.fetch_maps PROPERTIES TIMEOUT 120)
# Every random draw of the tool goes through models/rng.hpp (and the check
# notices the ones that do not).
add_test(NAME scripts.one_generator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/one_generator_test.sh ${PROJECT_SOURCE_DIR})

# The repository stands alone: nothing points at a file outside it (and the
# check catches injected references).
add_test(NAME docs.no_outside_refs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/no_outside_refs_test.sh ${PROJECT_SOURCE_DIR})

# pshield experiment on tiny runs: schemas, determinism over --jobs, the
# regret on a hand-made CSV, the plots' independent regret check, emitted
# jobs merged, bad arguments.
foreach(part table1 sweep fleet)
  add_test(NAME cli.experiment_${part}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/experiment_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR} ${part})
  set_tests_properties(cli.experiment_${part} PROPERTIES TIMEOUT 600)
endforeach()
# Hostile inputs end to end: devices, FIFOs, directories, oversized files,
# control characters, forged certificates; every run under a timeout.
add_test(NAME cli.hardening
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hardening_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.hardening PROPERTIES TIMEOUT 600 ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")
add_test(NAME cli.bad_corpus
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_corpus_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.bad_corpus PROPERTIES TIMEOUT 900 ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

# The fuzz targets (tests/fuzz/, one per file format) built without libFuzzer,
# each with a driver that replays its seeds (scripts/fuzz.sh --list-seeds):
# every target compiles in this build and reads its seeds with no finding;
# scripts/fuzz.sh runs the real campaigns under clang. The self-test makes a
# target abort on a seed, as a broken reader would, and must fail.
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/targets.cmake)
add_library(pshield_fuzz_replay_main OBJECT fuzz/replay_main.cpp)
target_link_libraries(pshield_fuzz_replay_main PRIVATE pshield_warnings)
function(pshield_fuzz_replay name)
  set(target pshield_fuzz_replay_${name})
  pshield_fuzz_executable(${target} ${name} ${ARGN})
  target_sources(${target} PRIVATE $<TARGET_OBJECTS:pshield_fuzz_replay_main>)
  add_test(NAME fuzz.replay.${name}
           COMMAND bash -c "set -o pipefail; bash \"$1\" --list-seeds ${name} | xargs -d '\\n' \"$2\"" replay
                   ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh $<TARGET_FILE:${target}>)
  set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 300)
endfunction()
pshield_fuzz_targets(pshield_fuzz_replay)
add_test(NAME fuzz.replay.self_test
         COMMAND bash -c "out=$(\"$1\" \"$2\" 2>&1) && exit 1; grep -q 'fuzz self-test' <<<\"$out\"" self_test
                 $<TARGET_FILE:pshield_fuzz_replay_scenario> ${PROJECT_SOURCE_DIR}/examples/exp1-narrow-corridor.json)
set_tests_properties(fuzz.replay.self_test PROPERTIES ENVIRONMENT "PSHIELD_FUZZ_SELFTEST=exp1-narrow-corridor")

# The Python package (python/): pytest suites over the build tree's package,
# with Debian's python3 (the one the module is built for).
if(PSHIELD_BUILD_PYTHON)
  set(_python_env "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}" "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
                  "PSHIELD_CLI=$<TARGET_FILE:pshield>" "PSHIELD_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  foreach(part api env fuzz)
    add_test(NAME python.${part}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${part}.py)
    set_tests_properties(python.${part} PROPERTIES ENVIRONMENT "${_python_env}" TIMEOUT 600)
  endforeach()
  add_test(NAME python.docs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/python_doc_test.sh $<TARGET_FILE:pshield> ${CMAKE_BINARY_DIR}/python
                   ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.docs PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}" TIMEOUT 300)
  add_test(NAME python.install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.sh ${CMAKE_BINARY_DIR}
                                       ${Python3_EXECUTABLE})
  # The benchmark script on a tiny fleet: it runs, and the three ways give the same episode.
  add_test(NAME python.bench
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/python_env.py --cli $<TARGET_FILE:pshield>
                   --agents 20 --steps 5 --repeat 1)
  set_tests_properties(python.bench PROPERTIES ENVIRONMENT "${_python_env}" TIMEOUT 300)
endif()
