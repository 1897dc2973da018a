// Metadata keeps attributes as raw bytes of their OIIO TypeDesc; conversion happens on access.
#include <facerelight/image.h>

#include <OpenImageIO/half.h>
#include <OpenImageIO/typedesc.h>

#include <cstring>

namespace facerelight {
namespace {

// All scalars of a numeric attribute as doubles; false if the type is not numeric.
bool numeric_values(const Attribute& a, std::vector<double>& out)
{
    const OIIO::TypeDesc t(a.type);
    if (t.basetype == OIIO::TypeDesc::STRING || t.basetype == OIIO::TypeDesc::UNKNOWN ||
        t.basetype == OIIO::TypeDesc::NONE || t.basetype == OIIO::TypeDesc::PTR)
        return false;
    const std::size_t scalar = t.basesize();
    if (scalar == 0 || a.bytes.size() % scalar) return false;
    const std::size_t n = a.bytes.size() / scalar;
    out.resize(n);
    const unsigned char* p = a.bytes.data();
    for (std::size_t i = 0; i < n; ++i, p += scalar) {
        switch (t.basetype) {
            case OIIO::TypeDesc::UINT8:
                out[i] = *reinterpret_cast<const std::uint8_t*>(p);
                break;
            case OIIO::TypeDesc::INT8:
                out[i] = *reinterpret_cast<const std::int8_t*>(p);
                break;
            case OIIO::TypeDesc::UINT16: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                out[i] = v;
                break;
            }
            case OIIO::TypeDesc::INT16: {
                std::int16_t v;
                std::memcpy(&v, p, 2);
                out[i] = v;
                break;
            }
            case OIIO::TypeDesc::UINT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                out[i] = v;
                break;
            }
            case OIIO::TypeDesc::INT: {
                std::int32_t v;
                std::memcpy(&v, p, 4);
                out[i] = v;
                break;
            }
            case OIIO::TypeDesc::UINT64: {
                std::uint64_t v;
                std::memcpy(&v, p, 8);
                out[i] = double(v);
                break;
            }
            case OIIO::TypeDesc::INT64: {
                std::int64_t v;
                std::memcpy(&v, p, 8);
                out[i] = double(v);
                break;
            }
            case OIIO::TypeDesc::HALF: {
                half v;
                std::memcpy(&v, p, 2);
                out[i] = float(v);
                break;
            }
            case OIIO::TypeDesc::FLOAT: {
                float v;
                std::memcpy(&v, p, 4);
                out[i] = v;
                break;
            }
            case OIIO::TypeDesc::DOUBLE: {
                double v;
                std::memcpy(&v, p, 8);
                out[i] = v;
                break;
            }
            default:
                return false;
        }
    }
    return true;
}

template <class T>
Attribute make_numeric(const std::string& name, const std::string& type, const T* v, std::size_t n)
{
    Attribute a;
    a.name = name;
    a.type = type;
    a.bytes.resize(n * sizeof(T));
    if (n) std::memcpy(a.bytes.data(), v, n * sizeof(T));
    return a;
}

}  // namespace

void Metadata::set(Attribute attribute)
{
    for (auto& a : m_attributes)
        if (a.name == attribute.name) {
            a = std::move(attribute);
            return;
        }
    m_attributes.push_back(std::move(attribute));
}

void Metadata::set_int(const std::string& name, int value)
{
    set(make_numeric(name, "int", &value, 1));
}

void Metadata::set_float(const std::string& name, float value)
{
    set(make_numeric(name, "float", &value, 1));
}

void Metadata::set_floats(const std::string& name, const float* values, std::size_t count)
{
    set(make_numeric(name, count == 1 ? "float" : "float[" + std::to_string(count) + "]", values,
                     count));
}

void Metadata::set_string(const std::string& name, const std::string& value)
{
    Attribute a;
    a.name = name;
    a.type = "string";
    a.strings = {value};
    set(std::move(a));
}

const Attribute* Metadata::find(std::string_view name) const
{
    for (const auto& a : m_attributes)
        if (a.name == name) return &a;
    return nullptr;
}

void Metadata::erase(std::string_view name)
{
    for (auto it = m_attributes.begin(); it != m_attributes.end(); ++it)
        if (it->name == name) {
            m_attributes.erase(it);
            return;
        }
}

std::optional<std::vector<float>> Metadata::get_floats(std::string_view name) const
{
    const Attribute* a = find(name);
    std::vector<double> v;
    if (!a || !numeric_values(*a, v)) return std::nullopt;
    return std::vector<float>(v.begin(), v.end());
}

std::optional<float> Metadata::get_float(std::string_view name) const
{
    auto v = get_floats(name);
    if (!v || v->size() != 1) return std::nullopt;
    return (*v)[0];
}

std::optional<int> Metadata::get_int(std::string_view name) const
{
    const Attribute* a = find(name);
    std::vector<double> v;
    if (!a || !numeric_values(*a, v) || v.size() != 1) return std::nullopt;
    return int(v[0]);
}

std::optional<std::string> Metadata::get_string(std::string_view name) const
{
    const Attribute* a = find(name);
    if (!a || a->strings.size() != 1) return std::nullopt;
    return a->strings[0];
}

}  // namespace facerelight
