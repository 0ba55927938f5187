add_library(pshield_synth
  src/shield.cpp)
add_library(pshield::synth ALIAS pshield_synth)
target_include_directories(pshield_synth PUBLIC include)
target_compile_features(pshield_synth PUBLIC cxx_std_20)
target_link_libraries(pshield_synth PUBLIC pshield::models PRIVATE pshield_warnings)
