# facerelight::decompose — render
target_sources(facerelight_decompose PRIVATE
  raster_setup.cpp
  rasterize.cpp
  vertex_normals.cpp)
