# The Python package `pshield`: one pybind11 translation unit (src/module.cpp;
# pybind11's headers are slow to compile) over the libraries, plus the CLI's
# policy training, method controllers and certificate evidence compiled in
# from cli/ (the same code `pshield run` and `pshield certify` use), and the
# pure-Python part in pshield/. The build tree holds an importable package:
#   PYTHONPATH=build/python python3 -c "import pshield"

# The static libraries go into a shared module.
foreach(lib pshield_models pshield_synth pshield_runtime pshield_verify pshield_floorplan)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

# NO_EXTRAS: no link-time optimisation (it re-optimises every library at each
# link, minutes on two cores) and no stripping.
pybind11_add_module(_pshield MODULE NO_EXTRAS src/module.cpp ${PROJECT_SOURCE_DIR}/cli/policy.cpp
                    ${PROJECT_SOURCE_DIR}/cli/controllers.cpp ${PROJECT_SOURCE_DIR}/cli/performance.cpp)
target_include_directories(_pshield PRIVATE ${PROJECT_SOURCE_DIR}/cli)
target_compile_definitions(_pshield PRIVATE PSHIELD_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(_pshield PRIVATE pshield::models pshield::synth pshield::runtime pshield::verify pshield::floorplan
                                       pshield_warnings)
set(PSHIELD_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/pshield)
set_target_properties(_pshield PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PSHIELD_PYTHON_PACKAGE_DIR})

set(PSHIELD_PYTHON_SOURCES __init__.py _errors.py _numpy.py spaces.py env.py policy.py)
foreach(f ${PSHIELD_PYTHON_SOURCES})
  configure_file(pshield/${f} ${PSHIELD_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Debian's layout for modules of every python3 version: lib/python3/dist-packages.
set(PSHIELD_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the pshield package, relative to the prefix")
install(TARGETS _pshield LIBRARY DESTINATION ${PSHIELD_PYTHON_INSTALL_DIR}/pshield)
list(TRANSFORM PSHIELD_PYTHON_SOURCES PREPEND pshield/)
install(FILES ${PSHIELD_PYTHON_SOURCES} DESTINATION ${PSHIELD_PYTHON_INSTALL_DIR}/pshield)
