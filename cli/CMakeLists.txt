configure_file(pshield_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/pshield_version.hpp @ONLY)
add_executable(pshield main.cpp validate.cpp show.cpp scen_gen.cpp certify.cpp explain.cpp export.cpp run.cpp run_summary.cpp controllers.cpp optimal.cpp train.cpp policy.cpp performance.cpp render.cpp rasterize.cpp
                       experiment.cpp experiment_support.cpp experiment_table1.cpp experiment_sweep.cpp
                       experiment_fleet.cpp version.cpp)
target_include_directories(pshield PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# The commit, re-read at every build; the header changes only with it, and
# only version.cpp includes it.
add_custom_target(pshield_git_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/pshield_git.hpp -P ${PROJECT_SOURCE_DIR}/cmake/PshieldGitVersion.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/pshield_git.hpp
                  COMMENT "Reading the git commit" VERBATIM)
add_dependencies(pshield pshield_git_version)
# pshield experiment finds the paper's scenarios and its plotting script in the source tree by default.
target_compile_definitions(pshield PRIVATE PSHIELD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                           PSHIELD_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
target_link_libraries(pshield PRIVATE pshield::models pshield::synth pshield::runtime pshield::verify pshield::render pshield::floorplan
                                      CLI11::CLI11 pshield_warnings)
# CLI11 is header-only and slow to parse; every subcommand file includes it.
target_precompile_headers(pshield PRIVATE <CLI/CLI.hpp>)

# The man page and the bash completion, generated from the CLI's --help.
set(_man ${CMAKE_CURRENT_BINARY_DIR}/pshield.1)
set(_completion ${CMAKE_CURRENT_BINARY_DIR}/pshield.bash-completion)
add_custom_command(OUTPUT ${_man} ${_completion}
                   COMMAND ${CMAKE_COMMAND} -DPSHIELD=$<TARGET_FILE:pshield> -DVERSION=${PROJECT_VERSION} -DMAN=${_man}
                           -DCOMPLETION=${_completion} -P ${PROJECT_SOURCE_DIR}/cmake/PshieldManPage.cmake
                   DEPENDS pshield ${PROJECT_SOURCE_DIR}/cmake/PshieldManPage.cmake
                   COMMENT "Generating pshield.1 and the bash completion from --help" VERBATIM)
add_custom_target(pshield_man ALL DEPENDS ${_man} ${_completion})

install(TARGETS pshield RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${_man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${_completion} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME pshield)
