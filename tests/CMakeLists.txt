include(GoogleTest)

# Tests that need the MovingAI maps find them through PSHIELD_MAP_PATH, as
# users do; it defaults to ../shared/data/movingai beside the checkout.
set(_default_map_path "$ENV{PSHIELD_MAP_PATH}")
if(NOT _default_map_path AND EXISTS "${PROJECT_SOURCE_DIR}/../shared/data/movingai")
  get_filename_component(_default_map_path "${PROJECT_SOURCE_DIR}/../shared/data/movingai" ABSOLUTE)
endif()
set(PSHIELD_TEST_MAP_PATH "${_default_map_path}" CACHE STRING "PSHIELD_MAP_PATH for the tests")

configure_file(test_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/pshield_test_config.hpp @ONLY)

add_executable(pshield_models_tests
  models/grid_test.cpp
  models/motion_test.cpp
  models/movingai_test.cpp
  models/scenario_io_test.cpp
  models/bad_input_test.cpp
  models/roundtrip_prop.cpp
  models/text_view_test.cpp)
target_include_directories(pshield_models_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pshield_models_tests PRIVATE pshield::models rapidcheck_gtest rapidcheck GTest::gtest_main
                                                   pshield_warnings)
gtest_discover_tests(pshield_models_tests PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}"
                     DISCOVERY_TIMEOUT 60)

add_executable(pshield_synth_tests
  synth/reach_test.cpp)
target_include_directories(pshield_synth_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pshield_synth_tests PRIVATE pshield::synth rapidcheck_gtest rapidcheck GTest::gtest_main
                                                  pshield_warnings)
gtest_discover_tests(pshield_synth_tests PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}"
                     DISCOVERY_TIMEOUT 60)

add_executable(pshield_runtime_tests
  runtime/pretrain_test.cpp
  runtime/simulator_test.cpp
  runtime/static_shield_test.cpp)
target_include_directories(pshield_runtime_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pshield_runtime_tests PRIVATE pshield::runtime rapidcheck_gtest rapidcheck GTest::gtest_main
                                                    pshield_warnings)
# One CTest test for the whole binary: the coverage check reads what the
# property before it counted.
add_test(NAME runtime.simulator COMMAND pshield_runtime_tests)
set_tests_properties(runtime.simulator PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

add_executable(pshield_verify_tests
  verify/certificate_test.cpp
  verify/compositional_test.cpp
  verify/exhaustive_test.cpp
  verify/mutation_test.cpp
  verify/verify_prop.cpp
  verify/winning_graph_test.cpp)
target_include_directories(pshield_verify_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pshield_verify_tests PRIVATE pshield::verify rapidcheck_gtest rapidcheck GTest::gtest_main
                                                   pshield_warnings)
gtest_discover_tests(pshield_verify_tests PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}"
                     DISCOVERY_TIMEOUT 60)

add_test(NAME cli.end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.end_to_end PROPERTIES ENVIRONMENT "PSHIELD_MAP_PATH=${PSHIELD_TEST_MAP_PATH}")

add_test(NAME spin.crosscheck
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/spin/spin_crosscheck.sh $<TARGET_FILE:pshield> ${PROJECT_SOURCE_DIR})

add_test(NAME schema.scenario_examples
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schema.py ${PROJECT_SOURCE_DIR})
