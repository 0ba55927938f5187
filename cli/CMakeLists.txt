configure_file(pshield_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/pshield_version.hpp @ONLY)
add_executable(pshield main.cpp validate.cpp show.cpp scen_gen.cpp certify.cpp export.cpp run.cpp controllers.cpp optimal.cpp train.cpp policy.cpp performance.cpp render.cpp rasterize.cpp
                       experiment.cpp experiment_support.cpp experiment_table1.cpp experiment_sweep.cpp
                       experiment_fleet.cpp)
target_include_directories(pshield PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# pshield experiment finds the paper's scenarios and its plotting script in the source tree by default.
target_compile_definitions(pshield PRIVATE PSHIELD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                           PSHIELD_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
target_link_libraries(pshield PRIVATE pshield::models pshield::synth pshield::runtime pshield::verify pshield::render pshield::floorplan
                                      CLI11::CLI11 pshield_warnings)
# CLI11 is header-only and slow to parse; every subcommand file includes it.
target_precompile_headers(pshield PRIVATE <CLI/CLI.hpp>)
