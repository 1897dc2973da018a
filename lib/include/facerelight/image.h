// Images with named, planar float channels and typed metadata.
//
// An Image is the unit every facerelight operation reads and writes: the photo, a multi-layer AOV
// file (DESIGN §5) and a relit result are all Images. Pixels are stored per channel as 32-bit
// floats, row-major, top row first (image frame of DESIGN §4: x right, y down, the centre of the
// top-left pixel of the data window is (0, 0)). Each channel remembers the pixel type it is written
// with (half/float for OpenEXR; 8/16-bit files receive only the display-referred beauty).
//
// Channel storage is shared between copies and detached on the first write (copy-on-write), so
// passing an AOV image through a command that only replaces R,G,B does not copy N, P, Z, ….
//
// Metadata holds every header attribute of the file it came from with its exact type (OIIO type
// strings such as "int", "float[27]", "string", "matrix", "timecode", "rational2i"), so plate
// metadata (timecode, framesPerSecond, owner, …) is carried through unchanged.
#pragma once

#include <facerelight/export.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facerelight {

/// The pixel type a channel is stored with in a file.
enum class PixelType : std::uint8_t { Half, Float, UInt8, UInt16 };

/// Inclusive integer box, as OpenEXR's data and display windows.
struct Box2i {
    int xmin = 0, ymin = 0, xmax = -1, ymax = -1;
    int width() const { return xmax - xmin + 1; }
    int height() const { return ymax - ymin + 1; }
    bool empty() const { return xmax < xmin || ymax < ymin; }
    bool operator==(const Box2i& o) const
    {
        return xmin == o.xmin && ymin == o.ymin && xmax == o.xmax && ymax == o.ymax;
    }
    bool operator!=(const Box2i& o) const { return !(*this == o); }
};

/// Allocates `count` floats for pixel data (uninitialised). Buffers of a few MB and more are
/// mapped with transparent huge pages: on these VMs touching fresh memory costs ~4 ms per MB with
/// 4 KiB pages and a tenth of that with 2 MiB pages, which dominates a 9 MP decomposition.
FACERELIGHT_API std::shared_ptr<float> allocate_pixels(std::size_t count);
/// The same, filled with +0.0f, without writing them: fresh pages read as zero. (On these VMs the
/// kernel's shared zero page is not used: *reading* a fresh page costs as much as writing it;
/// see the windowed channels of Channel.)
FACERELIGHT_API std::shared_ptr<float> allocate_zeroed_pixels(std::size_t count);

/// The stored part of a windowed channel: the pixels of `box` (pixel coordinates relative to the
/// data window's top-left, inclusive), row-major, box.width() floats a row, and one value for
/// every pixel outside the box. A face layer is its face's box, 0 (or far, for Z) elsewhere.
struct ChannelWindow {
    Box2i box;
    int frame_width = 0, frame_height = 0;  // of the image
    float outside = 0.0f;
    std::shared_ptr<const float> pixels;
};

/// One named channel: width × height floats, row-major.
///
/// A channel is either a full plane or *windowed* (ChannelWindow): only a box of it is stored.
/// data() of a windowed channel builds the full plane on first use (once, thread-safe) and
/// returns it; code that knows windows (the EXR writer) reads window() instead and never pays
/// for the outside. On these VMs every fresh page costs several ms per MB whether it is read or
/// written (no shared zero page), so a 9 MP decomposition keeps its 16 face layers windowed.
class FACERELIGHT_API Channel {
public:
    Channel();
    /// A channel of `count` pixels set to `fill` (+0 costs nothing: allocate_zeroed_pixels).
    Channel(std::string name, PixelType type, std::size_t count, float fill = 0.0f);
    /// A channel that takes over `pixels` without copying them.
    Channel(std::string name, PixelType type, std::vector<float>&& pixels);
    /// A windowed channel of frame_width × frame_height pixels holding `window` (not copied).
    Channel(std::string name, PixelType type, ChannelWindow window);

    const std::string& name() const { return m_name; }
    void set_name(std::string name) { m_name = std::move(name); }
    PixelType type() const { return m_type; }
    void set_type(PixelType type) { m_type = type; }
    std::size_t size() const;

    /// The full plane (built on first use for a windowed channel).
    const float* data() const;
    /// Writable pixels of the full plane; detaches from any copy that shares them. A windowed
    /// channel becomes a full one.
    float* mutable_data();
    /// The stored window, or nullptr for a full plane.
    const ChannelWindow* window() const;

private:
    struct Lazy;
    std::string m_name;
    PixelType m_type = PixelType::Half;
    std::size_t m_size = 0;
    std::shared_ptr<float> m_data;   // see pixel_buffer.cpp: large buffers use huge pages
    std::shared_ptr<Lazy> m_window;  // windowed channels: the window and its full plane
};

/// One header attribute, with its type as an OIIO TypeDesc string ("int", "float", "float[27]",
/// "string", "matrix", "vector", "timecode", "rational2i", …). Numeric values are kept as the raw
/// bytes of that type so that nothing is lost in a round trip; strings are kept as strings.
struct FACERELIGHT_API Attribute {
    std::string name;
    std::string type;
    std::vector<unsigned char> bytes;  // numeric types
    std::vector<std::string> strings;  // string types (one per array element)
};

/// An ordered set of attributes with typed accessors. Getters convert any numeric type (int,
/// float, double, vectors, matrices, arrays of them) to what is asked and return nullopt when the
/// attribute is absent or not convertible.
class FACERELIGHT_API Metadata {
public:
    void set_int(const std::string& name, int value);
    void set_float(const std::string& name, float value);
    /// Stored as "float[n]" (written to OpenEXR as a floatvector for n != 2,3,4,9,16).
    void set_floats(const std::string& name, const float* values, std::size_t count);
    void set_floats(const std::string& name, const std::vector<float>& values)
    {
        set_floats(name, values.data(), values.size());
    }
    void set_string(const std::string& name, const std::string& value);
    void set(Attribute attribute);

    std::optional<int> get_int(std::string_view name) const;
    std::optional<float> get_float(std::string_view name) const;
    std::optional<std::vector<float>> get_floats(std::string_view name) const;
    std::optional<std::string> get_string(std::string_view name) const;
    const Attribute* find(std::string_view name) const;

    bool contains(std::string_view name) const { return find(name) != nullptr; }
    void erase(std::string_view name);
    const std::vector<Attribute>& attributes() const { return m_attributes; }

private:
    std::vector<Attribute> m_attributes;
};

/// A multi-channel float image.
class FACERELIGHT_API Image {
public:
    Image();
    /// An image whose data window is (x, y) .. (x + width − 1, y + height − 1); the display window
    /// defaults to the data window.
    Image(int width, int height, int x = 0, int y = 0);

    int width() const { return m_width; }
    int height() const { return m_height; }
    std::size_t pixel_count() const { return std::size_t(m_width) * std::size_t(m_height); }
    Box2i data_window() const { return {m_x, m_y, m_x + m_width - 1, m_y + m_height - 1}; }
    Box2i display_window() const { return m_display; }
    void set_display_window(const Box2i& box) { m_display = box; }

    /// Adds (or replaces) a channel filled with `fill`; returns its pixels. A fill of +0 writes
    /// nothing (see allocate_zeroed_pixels): write only the pixels that differ.
    float* add_channel(const std::string& name, PixelType type, float fill = 0.0f);
    /// Adds (or replaces) a channel that takes over `pixels` (width × height) without a copy.
    void add_channel(const std::string& name, PixelType type, std::vector<float>&& pixels);
    /// Adds (or replaces) a channel that shares the pixels of `channel` (renamed to `name`).
    void add_channel(const std::string& name, const Channel& channel);
    void remove_channel(std::string_view name);
    /// Exact-name lookup; nullptr when absent.
    const Channel* find(std::string_view name) const;
    Channel* find(std::string_view name);
    /// Lookup of LAYER.COMP accepting the usual spellings of the component: R/r/red/X/x,
    /// G/g/green/Y/y, B/b/blue/Z/z, A/a/alpha (so N.x, N.red and N.X are the same channel). An
    /// empty layer means a top-level channel ("R"). nullptr when absent.
    const Channel* find(std::string_view layer, std::string_view component) const;
    Channel* find(std::string_view layer, std::string_view component);
    const std::vector<Channel>& channels() const { return m_channels; }
    std::vector<Channel>& channels() { return m_channels; }

    Metadata& metadata() { return m_metadata; }
    const Metadata& metadata() const { return m_metadata; }

    /// The OCIO colour space of R,G,B (empty: unknown). For AOV files this mirrors
    /// facerelight:workingSpace.
    const std::string& color_space() const { return m_color_space; }
    void set_color_space(std::string name) { m_color_space = std::move(name); }
    /// True once a display/view transform (or a conversion to an output space) has been applied,
    /// so that writing an 8/16-bit file applies none again (DESIGN §6).
    bool display_referred() const { return m_display_referred; }
    void set_display_referred(bool value) { m_display_referred = value; }

    /// The file this image was read from (empty if made in memory).
    const std::string& source_path() const { return m_source_path; }
    void set_source_path(std::string path) { m_source_path = std::move(path); }

private:
    int m_width = 0, m_height = 0, m_x = 0, m_y = 0;
    Box2i m_display;
    std::vector<Channel> m_channels;
    Metadata m_metadata;
    std::string m_color_space;
    bool m_display_referred = false;
    std::string m_source_path;
};

}  // namespace facerelight
