# Every dependency comes from a Debian 12 package (scripts/install-deps.sh).
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)

# CGAL is heavy: it is found here but only ever included by one or two
# translation units (floor plans).
find_package(CGAL 5.5 REQUIRED)

# SuiteSparse:GraphBLAS ships a find module that sets variables only; wrap it
# in an imported target of our own.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/SuiteSparse)
find_package(GraphBLAS QUIET)
if(NOT GRAPHBLAS_FOUND)
  find_path(GRAPHBLAS_INCLUDE_DIR GraphBLAS.h PATH_SUFFIXES suitesparse)
  find_library(GRAPHBLAS_LIBRARY graphblas)
endif()
if(NOT GRAPHBLAS_INCLUDE_DIR OR NOT GRAPHBLAS_LIBRARY)
  message(FATAL_ERROR "SuiteSparse:GraphBLAS not found: run scripts/install-deps.sh (package libgraphblas-dev)")
endif()
if(NOT TARGET pshield_deps::graphblas)
  add_library(pshield_deps::graphblas UNKNOWN IMPORTED)
  set_target_properties(pshield_deps::graphblas PROPERTIES IMPORTED_LOCATION "${GRAPHBLAS_LIBRARY}"
                                                           INTERFACE_INCLUDE_DIRECTORIES "${GRAPHBLAS_INCLUDE_DIR}")
endif()

# The schema checks use Debian's python3-jsonschema and the Python module is
# built against Debian's python3-numpy and pybind11, so prefer Debian's python3
# (a pyenv python3 on the PATH does not see Debian's packages).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(PSHIELD_BUILD_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
endif()
if(PSHIELD_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif()
if(PSHIELD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
