add_library(pshield_synth
  src/reach.cpp
  src/reach_boost.cpp
  src/reach_graphblas.cpp
  src/shield.cpp
  src/winning.cpp)
add_library(pshield::synth ALIAS pshield_synth)
target_include_directories(pshield_synth PUBLIC include)
target_compile_features(pshield_synth PUBLIC cxx_std_20)
target_link_libraries(pshield_synth PUBLIC pshield::models PRIVATE pshield_deps::graphblas Boost::graph pshield_warnings)
# Boost 1.74's write_graphml trips GCC 12's -Wmaybe-uninitialized on its own
# edge iterators (a false positive inside boost/graph/graphml.hpp); clang has no such option.
set_source_files_properties(src/winning.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
