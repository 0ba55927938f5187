cmake_minimum_required(VERSION 3.25)
project(pshield VERSION 0.1.0 DESCRIPTION "Certified decentralized shields for multi-agent grid worlds" LANGUAGES CXX)

# CGAL warns on an empty or Debug build type; Release is the sane default here.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PSHIELD_BUILD_TESTS "Build the test suite" ON)
option(PSHIELD_BUILD_BENCH "Build the benchmarks" ON)
option(PSHIELD_WERROR "Treat warnings as errors" OFF)
option(PSHIELD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PSHIELD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(PSHIELD_BUILD_PYTHON "Build the Python module (import pshield; pybind11)" ON)
if(PSHIELD_SANITIZE AND PSHIELD_BUILD_PYTHON)
  # An AddressSanitizer extension cannot be loaded into an uninstrumented python.
  message(STATUS "PSHIELD_SANITIZE: the Python module is not built (PSHIELD_BUILD_PYTHON is off)")
  set(PSHIELD_BUILD_PYTHON OFF)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(PshieldWarnings)
include(PshieldDependencies)

add_subdirectory(models)
add_subdirectory(synth)
add_subdirectory(runtime)
add_subdirectory(verify)
add_subdirectory(render)
add_subdirectory(floorplan)
add_subdirectory(cli)
if(PSHIELD_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: the binary, its man page and bash completion (cli/), and
# under share/pshield the formats' JSON Schemas, the examples and the maps
# they name.
install(FILES ${PROJECT_SOURCE_DIR}/docs/formats/scenario.schema.json ${PROJECT_SOURCE_DIR}/docs/formats/certificate.schema.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/pshield/schemas)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pshield/examples)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/movingai/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pshield/data/movingai)

# cpack -G DEB in the build folder: a Debian package of the same files.
set(CPACK_PACKAGE_NAME pshield)
set(CPACK_PACKAGE_CONTACT "pshield maintainers <pshield@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
include(CPack)

if(PSHIELD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(proofs)
endif()
if(PSHIELD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PSHIELD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
