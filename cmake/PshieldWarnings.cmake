# Warnings and sanitizers travel on a private interface target, never as
# global flags, so that third-party headers and consumers are unaffected.
add_library(pshield_warnings INTERFACE)
target_compile_options(pshield_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion -Wnon-virtual-dtor)
# GCC 12 reports -Wrestrict/-Wstringop-overflow false positives inside libstdc++'s
# std::string operator+ at -O2 and above (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(pshield_warnings INTERFACE -Wno-restrict)
endif()
if(PSHIELD_WERROR)
  target_compile_options(pshield_warnings INTERFACE -Werror)
endif()
if(PSHIELD_SANITIZE)
  target_compile_options(pshield_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=undefined)
  target_link_options(pshield_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(PSHIELD_FUZZ)
  # Coverage feedback for libFuzzer, and AddressSanitizer/UBSan, in every
  # pshield library, not only in the fuzz target: a read past a buffer inside a
  # parser is what the campaign is for. UBSan aborts, so libFuzzer sees it.
  target_compile_options(pshield_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=undefined)
  target_link_options(pshield_warnings INTERFACE -fsanitize=address,undefined)
endif()
