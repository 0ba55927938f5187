# Floor plans: pshield-floorplan/1 and its conservative rasterisation. CGAL is
# seen by src/rasterize.cpp alone (its cost is template instantiation).
find_package(CGAL REQUIRED)
add_library(pshield_floorplan src/floorplan_io.cpp src/rasterize.cpp)
add_library(pshield::floorplan ALIAS pshield_floorplan)
target_include_directories(pshield_floorplan PUBLIC include)
target_compile_features(pshield_floorplan PUBLIC cxx_std_20)
target_link_libraries(pshield_floorplan PUBLIC pshield::models PRIVATE CGAL::CGAL pshield_warnings)
