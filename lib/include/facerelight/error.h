// The one exception type of the facerelight libraries.
//
// Every fallible public call reports failure by throwing facerelight::Error with a one-line,
// human-readable message that names the file, layer, option or value at fault (for example
// "face.exr: missing layer N (N.X, N.Y, N.Z)"). The host prints it as
// "facerelight: error: <message>". Nothing throws across the plugin boundary: plugin commands are
// wrapped (see plugin.h) and turn exceptions into a status.
#pragma once

#include <facerelight/export.h>

#include <stdexcept>
#include <string>

namespace facerelight {

class FACERELIGHT_API Error : public std::runtime_error {
public:
    explicit Error(const std::string& message);
    ~Error() override;
};

}  // namespace facerelight
