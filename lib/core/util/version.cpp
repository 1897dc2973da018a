#include <facerelight/version.h>

namespace facerelight {

const char* version_string()
{
    return FACERELIGHT_VERSION_STRING;
}

}  // namespace facerelight
