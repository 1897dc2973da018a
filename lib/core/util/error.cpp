#include <facerelight/error.h>

namespace facerelight {

Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::~Error() = default;

}  // namespace facerelight
