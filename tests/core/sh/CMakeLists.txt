# tests of facerelight::core — sh (sources are added to test_core)
target_sources(test_core PRIVATE
  test_sh_convert.cpp
  test_sh_directional.cpp
  test_sh_latlong.cpp
  test_sh_rotate.cpp
  test_sh_shade.cpp
  test_sh_thesis_table1.cpp)
# The lat-long tests place their spots with OpenEXR's own LatLongMap, independently of the code.
target_link_libraries(test_core PRIVATE OpenEXR::OpenEXR)
