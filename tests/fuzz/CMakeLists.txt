# libFuzzer targets, one per file format pshield reads (scripts/fuzz.sh builds
# and runs them; docs/verification.md, "Fuzzing the readers"). Needs clang:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DPSHIELD_FUZZ=ON
# The libraries get coverage feedback and ASan/UBSan from pshield_warnings
# (cmake/PshieldWarnings.cmake); the CLI's readers (policies, explain, the
# performance evidence) are compiled into the targets that need them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PSHIELD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
set(PSHIELD_FUZZ_TARGETS)
function(pshield_add_fuzzer name)
  set(target pshield_fuzz_${name})
  pshield_fuzz_executable(${target} ${name} ${ARGN})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(PSHIELD_FUZZ_TARGETS ${PSHIELD_FUZZ_TARGETS} ${target} PARENT_SCOPE)
endfunction()
pshield_fuzz_targets(pshield_add_fuzzer)
add_custom_target(pshield_fuzz DEPENDS ${PSHIELD_FUZZ_TARGETS})
