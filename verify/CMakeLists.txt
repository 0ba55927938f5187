add_library(pshield_verify
  src/exhaustive.cpp)
add_library(pshield::verify ALIAS pshield_verify)
target_include_directories(pshield_verify PUBLIC include)
target_compile_features(pshield_verify PUBLIC cxx_std_20)
target_link_libraries(pshield_verify PUBLIC pshield::synth Threads::Threads PRIVATE pshield_warnings)
