# The `relight` plugin: links facerelight::core only (never dlib, never a model file).
facerelight_add_plugin(relight SOURCES relight_commands.cpp LIBS facerelight_core)
