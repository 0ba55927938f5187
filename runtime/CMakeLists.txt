add_library(pshield_runtime
  src/baselines.cpp
  src/coordination.cpp
  src/instances.cpp
  src/iql.cpp
  src/ours.cpp
  src/predictive.cpp
  src/pretrain.cpp
  src/simulator.cpp
  src/static_shield.cpp)
add_library(pshield::runtime ALIAS pshield_runtime)
target_include_directories(pshield_runtime PUBLIC include)
target_compile_features(pshield_runtime PUBLIC cxx_std_20)
target_link_libraries(pshield_runtime PUBLIC pshield::synth Threads::Threads PRIVATE pshield_warnings)
