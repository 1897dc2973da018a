# facerelight::core — plugin: the command registry, options and session shared with plugins.
target_sources(facerelight_core PRIVATE options.cpp registry.cpp session.cpp)
