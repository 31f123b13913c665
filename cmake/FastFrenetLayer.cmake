# fastfrenet_add_layer(<name> SOURCES <files...> DEPENDS <fastfrenet::targets...> [PRIVATE <libraries...>])
#
# One layer of the planner (docs/architecture.md): a library fastfrenet_<name> with the alias and export name
# fastfrenet::<name>, whose public headers are include/fastfrenet/<name>/*.hpp beside its CMakeLists.txt. Its include
# path holds only its own headers and those of the layers it DEPENDS on, so an include of a higher layer's header
# does not compile; scripts/check-layers reads the DEPENDS lists to say so by name.
function(fastfrenet_add_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;DEPENDS;PRIVATE")
  add_library(fastfrenet_${name} ${arg_SOURCES})
  add_library(fastfrenet::${name} ALIAS fastfrenet_${name})
  set_target_properties(fastfrenet_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME fastfrenet_${name})
  target_include_directories(fastfrenet_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(fastfrenet_${name} PUBLIC ${arg_DEPENDS} PRIVATE ${arg_PRIVATE} $<BUILD_INTERFACE:fastfrenet_flags>)
  install(TARGETS fastfrenet_${name} EXPORT fastfrenetTargets)
  install(DIRECTORY include/ DESTINATION include)
endfunction()
