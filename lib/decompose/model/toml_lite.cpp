#include "model/toml_lite.h"

#include <facerelight/error.h>

#include <limits>
#include <set>

namespace facerelight {

const TomlEntry* TomlTable::find(const std::string& key) const
{
    for (const auto& e : entries)
        if (e.key == key) return &e;
    return nullptr;
}

namespace {

class Parser {
public:
    Parser(const std::string& text, const std::string& source) : m_s(text), m_source(source) {}

    std::vector<TomlTable> parse()
    {
        std::vector<TomlTable> tables(1);
        std::set<std::string> seen_tables{""};
        std::set<std::string> seen_keys;
        while (true) {
            skip_blank_lines();
            if (at_end()) break;
            if (peek() == '[') {
                ++m_pos;
                if (peek() == '[') fail("arrays of tables ([[…]]) are not supported");
                skip_space();
                std::string name = key();
                while (peek() == '.') {
                    ++m_pos;
                    name += "." + key();
                }
                skip_space();
                expect(']', "']' to close the table header");
                if (!seen_tables.insert(name).second) fail("table [" + name + "] defined twice");
                tables.push_back({name, {}, m_line});
                seen_keys.clear();
            } else {
                TomlEntry e;
                e.key = key();
                skip_space();
                if (peek() == '.') fail("dotted keys are not supported");
                expect('=', "'=' after key '" + e.key + "'");
                skip_space();
                e.value = value();
                if (!seen_keys.insert(e.key).second) fail("key '" + e.key + "' defined twice");
                tables.back().entries.push_back(std::move(e));
            }
            end_of_line();
        }
        return tables;
    }

private:
    [[noreturn]] void fail(const std::string& what) const
    {
        throw Error(m_source + ":" + std::to_string(m_line) + ": " + what);
    }
    bool at_end() const { return m_pos >= m_s.size(); }
    char peek() const { return at_end() ? '\0' : m_s[m_pos]; }
    void expect(char c, const std::string& what)
    {
        if (peek() != c) fail("expected " + what);
        ++m_pos;
    }
    void skip_space()
    {
        while (peek() == ' ' || peek() == '\t') ++m_pos;
    }
    void skip_comment()
    {
        if (peek() != '#') return;
        while (!at_end() && peek() != '\n') ++m_pos;
    }
    bool newline()
    {
        if (peek() == '\r' && m_pos + 1 < m_s.size() && m_s[m_pos + 1] == '\n') ++m_pos;
        if (peek() != '\n') return false;
        ++m_pos;
        ++m_line;
        return true;
    }
    // Blank lines, comment lines and indentation before the next key or header.
    void skip_blank_lines()
    {
        while (true) {
            skip_space();
            skip_comment();
            if (!newline()) return;
        }
    }
    // After a key/value pair or header: only spaces and a comment before the newline.
    void end_of_line()
    {
        skip_space();
        skip_comment();
        if (!at_end() && !newline()) fail(std::string("unexpected '") + peek() + "' after value");
    }
    static bool bare_key_char(char c)
    {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
               c == '_' || c == '-';
    }
    std::string key()
    {
        if (peek() == '"') return basic_string();
        if (peek() == '\'') return literal_string();
        const std::size_t start = m_pos;
        while (bare_key_char(peek())) ++m_pos;
        if (m_pos == start) {
            if (at_end()) fail("expected a key, found the end of the file");
            fail(std::string("expected a key, found '") + peek() + "'");
        }
        return m_s.substr(start, m_pos - start);
    }
    static void append_utf8(std::string& out, unsigned long cp)
    {
        if (cp < 0x80) {
            out += char(cp);
        } else if (cp < 0x800) {
            out += char(0xC0 | (cp >> 6));
            out += char(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += char(0xE0 | (cp >> 12));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        } else {
            out += char(0xF0 | (cp >> 18));
            out += char(0x80 | ((cp >> 12) & 0x3F));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        }
    }
    std::string basic_string()
    {
        expect('"', "'\"'");
        // A third quote would open a multi-line string ("" alone is the empty string).
        if (m_s.compare(m_pos, 2, "\"\"") == 0) fail("multi-line strings are not supported");
        std::string out;
        while (true) {
            if (at_end() || peek() == '\n') fail("unterminated string");
            const char c = m_s[m_pos++];
            if (c == '"') return out;
            if (c != '\\') {
                out += c;
                continue;
            }
            const char e = peek();
            ++m_pos;
            switch (e) {
                case 'b':
                    out += '\b';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'n':
                    out += '\n';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case '"':
                    out += '"';
                    break;
                case '\\':
                    out += '\\';
                    break;
                case 'u':
                case 'U': {
                    const int digits = e == 'u' ? 4 : 8;
                    unsigned long cp = 0;
                    for (int i = 0; i < digits; ++i) {
                        const char h = peek();
                        int v = (h >= '0' && h <= '9')   ? h - '0'
                                : (h >= 'a' && h <= 'f') ? h - 'a' + 10
                                : (h >= 'A' && h <= 'F') ? h - 'A' + 10
                                                         : -1;
                        if (v < 0) fail("bad \\" + std::string(1, e) + " escape");
                        cp = cp * 16 + unsigned(v);
                        ++m_pos;
                    }
                    if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
                        fail("invalid unicode escape");
                    append_utf8(out, cp);
                    break;
                }
                default:
                    fail("unknown escape sequence in string");
            }
        }
    }
    std::string literal_string()
    {
        expect('\'', "'''");
        const std::size_t start = m_pos;
        while (!at_end() && peek() != '\'' && peek() != '\n') ++m_pos;
        if (peek() != '\'') fail("unterminated literal string");
        std::string out = m_s.substr(start, m_pos - start);
        ++m_pos;
        return out;
    }
    std::int64_t integer()
    {
        bool negative = false;
        if (peek() == '+' || peek() == '-') {
            negative = peek() == '-';
            ++m_pos;
        }
        if (!(peek() >= '0' && peek() <= '9')) fail("expected a value");
        const std::size_t start = m_pos;
        std::uint64_t v = 0;
        const std::uint64_t limit = std::uint64_t(std::numeric_limits<std::int64_t>::max()) + 1;
        bool last_digit = false;
        while (true) {
            const char c = peek();
            if (c >= '0' && c <= '9') {
                v = v * 10 + std::uint64_t(c - '0');
                if (v > limit) fail("integer out of range");
                last_digit = true;
            } else if (c == '_' && last_digit) {
                last_digit = false;
            } else {
                break;
            }
            ++m_pos;
        }
        if (!last_digit) fail("malformed integer");
        if (m_s[start] == '0' && m_pos - start > 1) fail("leading zeros are not allowed in TOML");
        const char c = peek();
        if (c == '.' || c == 'e' || c == 'E' || c == 'x' || c == 'o' || c == 'b' || c == ':' ||
            c == '-')
            fail("unsupported number (only decimal integers are read)");
        if (!negative && v == limit) fail("integer out of range");
        return negative ? std::int64_t(0 - v) : std::int64_t(v);
    }
    // Inside arrays newlines and comments are white space.
    void skip_array_space()
    {
        while (true) {
            skip_space();
            skip_comment();
            if (!newline()) return;
        }
    }
    TomlValue value()
    {
        TomlValue v;
        v.line = m_line;
        const char c = peek();
        if (c == '"') {
            v.kind = TomlValue::Kind::String;
            v.string = basic_string();
        } else if (c == '\'') {
            v.kind = TomlValue::Kind::String;
            v.string = literal_string();
        } else if (c == '[') {
            if (++m_depth > 64) fail("arrays nested too deeply");
            ++m_pos;
            v.kind = TomlValue::Kind::Array;
            while (true) {
                skip_array_space();
                if (peek() == ']') break;
                v.array.push_back(value());
                skip_array_space();
                if (peek() == ',') {
                    ++m_pos;
                    continue;
                }
                if (peek() != ']') {
                    if (at_end()) fail("unterminated array");
                    fail("expected ',' or ']' in array");
                }
            }
            ++m_pos;
            --m_depth;
        } else if ((c >= '0' && c <= '9') || c == '+' || c == '-') {
            v.kind = TomlValue::Kind::Integer;
            v.integer = integer();
        } else if (c == '{') {
            fail("inline tables are not supported");
        } else if (at_end() || c == '\n' || c == '#') {
            fail("missing value");
        } else {
            fail("unsupported value (only integers, strings and arrays are read)");
        }
        return v;
    }

    const std::string& m_s;
    std::string m_source;
    std::size_t m_pos = 0;
    int m_line = 1;
    int m_depth = 0;
};

}  // namespace

std::vector<TomlTable> parse_toml_lite(const std::string& text, const std::string& source)
{
    return Parser(text, source).parse();
}

}  // namespace facerelight
