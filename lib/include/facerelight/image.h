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
/// The same, filled with +0.0f. Large buffers cost nothing until written: their fresh pages read
/// as zero, so the untouched outside of a face layer never becomes resident memory.
FACERELIGHT_API std::shared_ptr<float> allocate_zeroed_pixels(std::size_t count);

/// One named channel: width × height floats, row-major.
class FACERELIGHT_API Channel {
public:
    Channel();
    /// A channel of `count` pixels set to `fill` (+0 costs nothing: allocate_zeroed_pixels).
    Channel(std::string name, PixelType type, std::size_t count, float fill = 0.0f);
    /// A channel that takes over `pixels` without copying them.
    Channel(std::string name, PixelType type, std::vector<float>&& pixels);

    const std::string& name() const { return m_name; }
    void set_name(std::string name) { m_name = std::move(name); }
    PixelType type() const { return m_type; }
    void set_type(PixelType type) { m_type = type; }
    std::size_t size() const;

    const float* data() const;
    /// Writable pixels; detaches from any copy that shares them.
    float* mutable_data();

private:
    std::string m_name;
    PixelType m_type = PixelType::Half;
    std::size_t m_size = 0;
    std::shared_ptr<float> m_data;  // see pixel_buffer.cpp: large buffers use huge pages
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
