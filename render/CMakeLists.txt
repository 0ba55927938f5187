# Pictures: SVG, PNG (librsvg) and the HTML replay page. Depends on models/
# and synth/ (the winning-region heatmap), never on runtime/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PSHIELD_RSVG REQUIRED IMPORTED_TARGET librsvg-2.0 cairo)
# giflib writes `pshield render -o x.gif` (Debian's libgif-dev).
pkg_check_modules(PSHIELD_GIF REQUIRED IMPORTED_TARGET libgif)

# The replay page's script and style sheet live as files and are embedded in
# the library; editing them re-runs CMake.
set(_assets ${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.js ${CMAKE_CURRENT_SOURCE_DIR}/assets/replay.css)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_assets})
file(READ assets/replay.js PSHIELD_REPLAY_JS)
file(READ assets/replay.css PSHIELD_REPLAY_CSS)
foreach(_text PSHIELD_REPLAY_JS PSHIELD_REPLAY_CSS)
  string(FIND "${${_text}}" ")pshield_asset" _clash)
  if(NOT _clash EQUAL -1)
    message(FATAL_ERROR "render/assets: ${_text} contains the raw string delimiter )pshield_asset")
  endif()
endforeach()
configure_file(src/assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp @ONLY)

add_library(pshield_render
  src/input.cpp
  src/svg.cpp
  src/html.cpp
  src/png.cpp
  src/gif.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp)
add_library(pshield::render ALIAS pshield_render)
target_include_directories(pshield_render PUBLIC include PRIVATE src)
target_compile_features(pshield_render PUBLIC cxx_std_20)
target_link_libraries(pshield_render PUBLIC pshield::models PRIVATE pshield::synth pshield_warnings)
# librsvg, cairo and GLib are seen by png.cpp alone.
target_link_libraries(pshield_render PRIVATE PkgConfig::PSHIELD_RSVG PkgConfig::PSHIELD_GIF)
