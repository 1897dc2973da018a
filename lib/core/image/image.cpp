#include <facerelight/image.h>

#include <facerelight/error.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>

namespace facerelight {

Channel::Channel() = default;

Channel::Channel(std::string name, PixelType type, std::size_t count, float fill)
    : m_name(std::move(name)), m_type(type), m_size(count)
{
    if (fill == 0.0f && !std::signbit(fill)) {
        m_data = allocate_zeroed_pixels(count);
        return;
    }
    m_data = allocate_pixels(count);
    std::fill(m_data.get(), m_data.get() + count, fill);
}

Channel::Channel(std::string name, PixelType type, std::vector<float>&& pixels)
    : m_name(std::move(name)), m_type(type), m_size(pixels.size())
{
    auto holder = std::make_shared<std::vector<float>>(std::move(pixels));
    m_data = std::shared_ptr<float>(holder, holder->data());
}

struct Channel::Lazy {
    ChannelWindow window;
    std::once_flag once;
    std::shared_ptr<float> full;
};

Channel::Channel(std::string name, PixelType type, ChannelWindow window)
    : m_name(std::move(name)),
      m_type(type),
      m_size(std::size_t(std::max(0, window.frame_width)) *
             std::size_t(std::max(0, window.frame_height)))
{
    const Box2i& b = window.box;
    const bool inside = b.empty() || (b.xmin >= 0 && b.ymin >= 0 && b.xmax < window.frame_width &&
                                      b.ymax < window.frame_height);
    if (!inside || (!b.empty() && !window.pixels))
        throw Error("channel " + m_name + ": window outside its frame");
    m_window = std::make_shared<Lazy>();
    m_window->window = std::move(window);
}

const ChannelWindow* Channel::window() const
{
    return m_window ? &m_window->window : nullptr;
}

std::size_t Channel::size() const
{
    return m_size;
}

const float* Channel::data() const
{
    if (!m_window) return m_data.get();
    Lazy& lazy = *m_window;
    std::call_once(lazy.once, [&] {
        const ChannelWindow& w = lazy.window;
        const std::size_t fw = std::size_t(w.frame_width);
        std::shared_ptr<float> full = allocate_pixels(std::max<std::size_t>(1, m_size));
        float* p = full.get();
        const Box2i& b = w.box;
        for (int y = 0; y < w.frame_height; ++y) {
            float* row = p + std::size_t(y) * fw;
            if (b.empty() || y < b.ymin || y > b.ymax) {
                std::fill(row, row + fw, w.outside);
                continue;
            }
            std::fill(row, row + b.xmin, w.outside);
            const float* src = w.pixels.get() + std::size_t(y - b.ymin) * std::size_t(b.width());
            std::copy(src, src + b.width(), row + b.xmin);
            std::fill(row + b.xmax + 1, row + fw, w.outside);
        }
        lazy.full = std::move(full);
    });
    return lazy.full.get();
}

float* Channel::mutable_data()
{
    if (m_window) {
        data();  // builds the full plane
        m_data = m_window->full;
        m_window.reset();
    }
    if (m_data && m_data.use_count() > 1) {
        std::shared_ptr<float> copy = allocate_pixels(m_size);
        std::copy(m_data.get(), m_data.get() + m_size, copy.get());
        m_data = std::move(copy);
    }
    return m_data.get();
}

Image::Image() = default;

Image::Image(int width, int height, int x, int y)
    : m_width(std::max(0, width)),
      m_height(std::max(0, height)),
      m_x(x),
      m_y(y),
      m_display{x, y, x + std::max(0, width) - 1, y + std::max(0, height) - 1}
{
}

float* Image::add_channel(const std::string& name, PixelType type, float fill)
{
    Channel ch(name, type, pixel_count(), fill);
    if (Channel* existing = find(name)) {
        *existing = std::move(ch);
        return existing->mutable_data();
    }
    m_channels.push_back(std::move(ch));
    return m_channels.back().mutable_data();
}

void Image::add_channel(const std::string& name, PixelType type, std::vector<float>&& pixels)
{
    if (pixels.size() != pixel_count())
        throw Error("channel " + name + " has " + std::to_string(pixels.size()) +
                    " pixels, the image " + std::to_string(pixel_count()));
    add_channel(name, Channel(name, type, std::move(pixels)));
}

void Image::add_channel(const std::string& name, const Channel& channel)
{
    if (channel.size() != pixel_count())
        throw Error("channel " + channel.name() + " has " + std::to_string(channel.size()) +
                    " pixels, the image " + std::to_string(pixel_count()));
    Channel ch = channel;
    ch.set_name(name);
    if (Channel* existing = find(name)) {
        *existing = std::move(ch);
        return;
    }
    m_channels.push_back(std::move(ch));
}

void Image::remove_channel(std::string_view name)
{
    m_channels.erase(std::remove_if(m_channels.begin(), m_channels.end(),
                                    [&](const Channel& c) { return c.name() == name; }),
                     m_channels.end());
}

const Channel* Image::find(std::string_view name) const
{
    for (const auto& c : m_channels)
        if (c.name() == name) return &c;
    return nullptr;
}

Channel* Image::find(std::string_view name)
{
    return const_cast<Channel*>(static_cast<const Image*>(this)->find(name));
}

namespace {

// Spellings of one channel component that readers accept (DESIGN §5).
const std::vector<std::string_view>* component_aliases(std::string_view comp)
{
    static const std::array<std::vector<std::string_view>, 4> classes = {{
        {"R", "r", "red", "Red", "RED", "X", "x"},
        {"G", "g", "green", "Green", "GREEN", "Y", "y"},
        {"B", "b", "blue", "Blue", "BLUE", "Z", "z"},
        {"A", "a", "alpha", "Alpha", "ALPHA"},
    }};
    for (const auto& cls : classes)
        for (auto s : cls)
            if (s == comp) return &cls;
    return nullptr;
}

}  // namespace

const Channel* Image::find(std::string_view layer, std::string_view component) const
{
    const std::string prefix = layer.empty() ? std::string() : std::string(layer) + ".";
    if (const Channel* c = find(prefix + std::string(component))) return c;
    if (const auto* aliases = component_aliases(component))
        for (auto alias : *aliases)
            if (const Channel* c = find(prefix + std::string(alias))) return c;
    return nullptr;
}

Channel* Image::find(std::string_view layer, std::string_view component)
{
    return const_cast<Channel*>(static_cast<const Image*>(this)->find(layer, component));
}

}  // namespace facerelight
