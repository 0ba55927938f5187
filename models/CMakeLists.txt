add_library(pshield_models
  src/assert.cpp
  src/error.cpp
  src/grid.cpp
  src/input_file.cpp
  src/map_search.cpp
  src/motion.cpp
  src/movingai.cpp
  src/scenario.cpp
  src/scenario_io.cpp
  src/text_view.cpp
  src/validate.cpp
  src/world.cpp)
add_library(pshield::models ALIAS pshield_models)
target_include_directories(pshield_models PUBLIC include)
target_compile_features(pshield_models PUBLIC cxx_std_20)
target_link_libraries(pshield_models PUBLIC nlohmann_json::nlohmann_json PRIVATE pshield_warnings)
