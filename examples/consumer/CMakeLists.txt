# An outside project that uses the installed facerelight package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-consumer
# It needs neither OCIO's, OIIO's nor dlib's CMake files: only Eigen is a public dependency.
cmake_minimum_required(VERSION 3.20)
project(facerelight_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(facerelight 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE facerelight::core facerelight::decompose)
