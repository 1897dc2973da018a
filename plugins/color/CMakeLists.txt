# The `color` plugin: --colorconvert, --ociodisplay.
facerelight_add_plugin(color SOURCES color_commands.cpp LIBS facerelight_core)
