# plugins/: the host command and one folder per plugin. Each plugin is a MODULE library written
# to <build>/lib/facerelight/plugins/ and installed to <prefix>/lib/facerelight/plugins/.
function(facerelight_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(plugin_${name} MODULE ${P_SOURCES})
  target_link_libraries(plugin_${name} PRIVATE ${P_LIBS})
  set_target_properties(plugin_${name} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${FACERELIGHT_BUILD_PLUGIN_DIR}
    INSTALL_RPATH "$ORIGIN/../..")
  install(TARGETS plugin_${name} LIBRARY DESTINATION ${FACERELIGHT_INSTALL_PLUGIN_DIR})
endfunction()

add_subdirectory(host)
add_subdirectory(info)
add_subdirectory(color)
add_subdirectory(relight)
add_subdirectory(decompose)
