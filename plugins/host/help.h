// --help, --version and --plugins texts, generated from the commands' own declarations.
#pragma once

#include "plugin_loader.h"

#include <facerelight/plugin.h>

#include <string>

namespace facerelight::host {

std::string help_text(const CommandRegistry& registry, const PluginLoader& plugins);
/// Help of one command ("" if unknown).
std::string command_help(const RegisteredCommand& command);
std::string plugins_text(const CommandRegistry& registry, const PluginLoader& plugins);

}  // namespace facerelight::host
