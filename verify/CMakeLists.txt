configure_file(pshield_verify_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/pshield_verify_version.hpp @ONLY)
add_library(pshield_verify
  src/certificate.cpp
  src/certificate_shape.cpp
  src/compositional.cpp
  src/exhaustive.cpp
  src/optimal.cpp
  src/promela.cpp)
add_library(pshield::verify ALIAS pshield_verify)
target_include_directories(pshield_verify PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(pshield_verify PUBLIC cxx_std_20)
target_link_libraries(pshield_verify PUBLIC pshield::synth Threads::Threads PRIVATE OpenSSL::Crypto pshield_warnings)
