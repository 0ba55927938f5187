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

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PshieldWarnings)
include(PshieldDependencies)

add_subdirectory(models)
add_subdirectory(synth)
add_subdirectory(runtime)
add_subdirectory(verify)
add_subdirectory(cli)

if(PSHIELD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(proofs)
endif()
if(PSHIELD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
