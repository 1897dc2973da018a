# An example plugin built out of tree against the installed facerelight package:
#   cmake -S examples/exposure_plugin -B build-exposure -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-exposure
#   FACERELIGHT_PLUGIN_PATH=$PWD/build-exposure facerelight face.exr --exposure 1 -o brighter.exr
cmake_minimum_required(VERSION 3.20)
project(facerelight_exposure_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(facerelight 0.1 CONFIG REQUIRED)
add_library(exposure MODULE exposure.cpp)
set_target_properties(exposure PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden)
target_link_libraries(exposure PRIVATE facerelight::core)
