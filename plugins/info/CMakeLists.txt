# The `info` plugin: --info.
facerelight_add_plugin(info SOURCES info.cpp LIBS facerelight_core nlohmann_json::nlohmann_json)
