# Pictures of planning cycles (cairo) and animated GIFs of runs (giflib). Used by the fastfrenet app; not part of
# the installed kernel/planner packages (it adds cairo and giflib to whoever links it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(GIF REQUIRED)
add_library(fastfrenet_viz src/scene.cpp src/chart.cpp src/gif_writer.cpp)
add_library(fastfrenet::viz ALIAS fastfrenet_viz)
target_include_directories(fastfrenet_viz PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(fastfrenet_viz PUBLIC fastfrenet::simulation PRIVATE PkgConfig::CAIRO GIF::GIF $<BUILD_INTERFACE:fastfrenet_flags>)
