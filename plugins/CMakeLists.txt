# plugins/: the host command and one folder per plugin. Each plugin is a MODULE library written
# to <build>/lib/facerelight/plugins/ and installed to <prefix>/lib/facerelight/plugins/.
function(facerelight_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${P_SOURCES})
  target_link_libraries(${name} PRIVATE ${P_LIBS})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${FACERELIGHT_BUILD_PLUGIN_DIR}
    INSTALL_RPATH "$ORIGIN/../..")
  install(TARGETS ${name} LIBRARY DESTINATION ${FACERELIGHT_INSTALL_PLUGIN_DIR})
endfunction()

add_subdirectory(host)
add_subdirectory(info)
