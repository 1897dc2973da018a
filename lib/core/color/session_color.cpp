// Session::color(): the run's colour configuration, loaded once on first use.
#include <facerelight/color.h>
#include <facerelight/session.h>

namespace facerelight {

const ColorConfig& Session::color() const
{
    std::lock_guard<std::mutex> lock(m_color_mutex);
    if (!m_color) {
        m_color = std::make_shared<const ColorConfig>(ColorConfig::load(m_color_config_path));
        if (!m_color->warning().empty()) warn(m_color->warning());
    }
    return *m_color;
}

}  // namespace facerelight
