#include "graph/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unordered_set>

namespace texgraph {

const JsonValue::Member* JsonValue::find(std::string_view key) const {
    for (const auto& m : members)
        if (m.key == key) return &m;
    return nullptr;
}

std::string JsonValue::describe() const {
    switch (kind) {
        case Kind::Null:
            return "null";
        case Kind::Bool:
            return boolean ? "true" : "false";
        case Kind::Number: {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.17g", number);
            return buf;
        }
        case Kind::String: {
            std::string s = string.size() > 40 ? string.substr(0, 40) + "..." : string;
            return "\"" + s + "\"";
        }
        case Kind::Array:
            return "an array";
        case Kind::Object:
            return "an object";
    }
    return "?";
}

namespace {

class Reader {
public:
    Reader(std::string_view text, JsonError& err, int max_depth)
        : m_text(text), m_err(err), m_max_depth(max_depth) {}

    std::optional<JsonValue> document() {
        // A UTF-8 byte order mark (as some Windows editors write) is not part of the text.
        if (m_text.substr(0, 3) == "\xEF\xBB\xBF") m_pos = m_line_start = 3;
        skip_space();
        JsonValue v;
        if (!value(v, 0)) return std::nullopt;
        skip_space();
        if (m_pos < m_text.size()) return fail("unexpected text after the JSON document");
        return v;
    }

private:
    std::string_view m_text;
    JsonError& m_err;
    int m_max_depth;
    size_t m_pos = 0;
    int m_line = 1;
    size_t m_line_start = 0;

    SourceLoc here() const { return {m_line, static_cast<int>(m_pos - m_line_start) + 1}; }

    std::nullopt_t fail(std::string message) { return fail_at(here(), std::move(message)); }
    std::nullopt_t fail_at(SourceLoc loc, std::string message) {
        if (m_err.message.empty()) m_err = {loc, std::move(message)};
        return std::nullopt;
    }

    bool at_end() const { return m_pos >= m_text.size(); }
    char peek() const { return at_end() ? '\0' : m_text[m_pos]; }

    void skip_space() {
        while (!at_end()) {
            const char c = m_text[m_pos];
            if (c == '\n') {
                ++m_pos;
                ++m_line;
                m_line_start = m_pos;
            } else if (c == ' ' || c == '\t' || c == '\r') {
                ++m_pos;
            } else {
                break;
            }
        }
    }

    std::string describe_here() const {
        if (at_end()) return "the end of the file";
        const unsigned char c = static_cast<unsigned char>(m_text[m_pos]);
        if (c >= 0x20 && c < 0x7f) return std::string("'") + static_cast<char>(c) + "'";
        char buf[16];
        std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
        return buf;
    }

    bool value(JsonValue& v, int depth) {
        v.loc = here();
        if (at_end()) return fail("expected a value, got the end of the file"), false;
        const char c = peek();
        if (c == '{' || c == '[') {
            if (depth >= m_max_depth)
                return fail("nesting deeper than " + std::to_string(m_max_depth) + " levels"), false;
            return c == '{' ? object(v, depth) : array(v, depth);
        }
        if (c == '"') {
            v.kind = JsonValue::Kind::String;
            return string(v.string);
        }
        if (c == '-' || (c >= '0' && c <= '9')) return number(v);
        if (literal("true")) {
            v.kind = JsonValue::Kind::Bool;
            v.boolean = true;
            return true;
        }
        if (literal("false")) {
            v.kind = JsonValue::Kind::Bool;
            return true;
        }
        if (literal("null")) return true;
        return fail("expected a value, got " + describe_here()), false;
    }

    bool literal(std::string_view word) {
        if (m_text.substr(m_pos, word.size()) != word) return false;
        m_pos += word.size();
        return true;
    }

    bool object(JsonValue& v, int depth) {
        v.kind = JsonValue::Kind::Object;
        std::unordered_set<std::string> keys;  // duplicate detection without a scan per key
        ++m_pos;                               // '{'
        skip_space();
        if (peek() == '}') {
            ++m_pos;
            return true;
        }
        for (;;) {
            skip_space();
            if (peek() != '"') return fail("expected a string key, got " + describe_here()), false;
            JsonValue::Member m;
            m.key_loc = here();
            if (!string(m.key)) return false;
            if (!keys.insert(m.key).second)
                return fail_at(m.key_loc, "duplicate key \"" + m.key + "\""), false;
            skip_space();
            if (peek() != ':') return fail("expected ':' after a key, got " + describe_here()), false;
            ++m_pos;
            skip_space();
            if (!value(m.value, depth + 1)) return false;
            v.members.push_back(std::move(m));
            skip_space();
            if (peek() == ',') {
                ++m_pos;
                continue;
            }
            if (peek() == '}') {
                ++m_pos;
                return true;
            }
            return fail("expected ',' or '}' after an object member, got " + describe_here()), false;
        }
    }

    bool array(JsonValue& v, int depth) {
        v.kind = JsonValue::Kind::Array;
        ++m_pos;  // '['
        skip_space();
        if (peek() == ']') {
            ++m_pos;
            return true;
        }
        for (;;) {
            skip_space();
            JsonValue item;
            if (!value(item, depth + 1)) return false;
            v.items.push_back(std::move(item));
            skip_space();
            if (peek() == ',') {
                ++m_pos;
                continue;
            }
            if (peek() == ']') {
                ++m_pos;
                return true;
            }
            return fail("expected ',' or ']' after an array element, got " + describe_here()), false;
        }
    }

    static void append_utf8(std::string& out, uint32_t cp) {
        if (cp < 0x80) {
            out += static_cast<char>(cp);
        } else if (cp < 0x800) {
            out += static_cast<char>(0xc0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        } else if (cp < 0x10000) {
            out += static_cast<char>(0xe0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        } else {
            out += static_cast<char>(0xf0 | (cp >> 18));
            out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        }
    }

    bool hex4(uint32_t& out) {
        out = 0;
        for (int i = 0; i < 4; ++i) {
            if (at_end()) return fail("unterminated \\u escape"), false;
            const char c = m_text[m_pos];
            out <<= 4;
            if (c >= '0' && c <= '9')
                out |= static_cast<uint32_t>(c - '0');
            else if (c >= 'a' && c <= 'f')
                out |= static_cast<uint32_t>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F')
                out |= static_cast<uint32_t>(c - 'A' + 10);
            else
                return fail("invalid hex digit in \\u escape"), false;  // at the digit
            ++m_pos;
        }
        return true;
    }

    bool string(std::string& out) {
        const SourceLoc start = here();
        ++m_pos;  // opening quote
        for (;;) {
            if (at_end()) return fail_at(start, "unterminated string"), false;
            const char c = m_text[m_pos];
            if (c == '"') {
                ++m_pos;
                return true;
            }
            if (static_cast<unsigned char>(c) < 0x20)
                return fail(c == '\n' ? "unterminated string (newline inside a string)"
                                      : "control character inside a string"),
                       false;
            if (c != '\\') {
                out += c;
                ++m_pos;
                continue;
            }
            const SourceLoc escape = here();  // escape errors point at the backslash
            ++m_pos;
            if (at_end()) return fail_at(start, "unterminated string"), false;
            const char e = m_text[m_pos++];
            switch (e) {
                case '"':
                    out += '"';
                    break;
                case '\\':
                    out += '\\';
                    break;
                case '/':
                    out += '/';
                    break;
                case 'b':
                    out += '\b';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'n':
                    out += '\n';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'u': {
                    uint32_t cp = 0;
                    if (!hex4(cp)) return false;
                    if (cp >= 0xd800 && cp < 0xdc00) {
                        uint32_t lo = 0;
                        if (m_text.substr(m_pos, 2) != "\\u")
                            return fail_at(escape, "unpaired surrogate in \\u escape"), false;
                        m_pos += 2;
                        if (!hex4(lo)) return false;
                        if (lo < 0xdc00 || lo >= 0xe000)
                            return fail_at(escape, "unpaired surrogate in \\u escape"), false;
                        cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
                    } else if (cp >= 0xdc00 && cp < 0xe000) {
                        return fail_at(escape, "unpaired surrogate in \\u escape"), false;
                    }
                    append_utf8(out, cp);
                    break;
                }
                default:
                    return fail_at(escape, std::string("invalid escape '\\") + e + "'"), false;
            }
        }
    }

    bool number(JsonValue& v) {
        const size_t start = m_pos;
        auto digits = [&] {
            const size_t s = m_pos;
            while (!at_end() && m_text[m_pos] >= '0' && m_text[m_pos] <= '9') ++m_pos;
            return m_pos > s;
        };
        if (peek() == '-') ++m_pos;
        if (peek() == '0') {
            ++m_pos;
            if (peek() >= '0' && peek() <= '9')
                return fail_at(v.loc, "invalid number: leading zeros are not allowed"), false;
        } else if (!digits()) {
            return fail("invalid number"), false;
        }
        bool integral = true;
        if (peek() == '.') {
            ++m_pos;
            integral = false;
            if (!digits()) return fail("invalid number: expected digits after '.'"), false;
        }
        if (peek() == 'e' || peek() == 'E') {
            ++m_pos;
            integral = false;
            if (peek() == '+' || peek() == '-') ++m_pos;
            if (!digits()) return fail("invalid number: expected digits in the exponent"), false;
        }
        if (!at_end() && ((m_text[m_pos] >= 'a' && m_text[m_pos] <= 'z') ||
                          (m_text[m_pos] >= 'A' && m_text[m_pos] <= 'Z') || m_text[m_pos] == '.'))
            return fail("invalid number"), false;
        double d = 0.0;
        const auto res = std::from_chars(m_text.data() + start, m_text.data() + m_pos, d);
        if (res.ec == std::errc::result_out_of_range) {
            // Underflow (1e-400) reads as zero or a subnormal, as strtod does; overflow fails.
            const double u = std::strtod(std::string(m_text.substr(start, m_pos - start)).c_str(), nullptr);
            if (std::isfinite(u) && std::fabs(u) < 1.0) {
                v.kind = JsonValue::Kind::Number;
                v.number = u;
                v.integral = integral;
                return true;
            }
        }
        if (res.ec == std::errc::result_out_of_range || !std::isfinite(d))
            return fail_at(v.loc, "number out of range: " + std::string(m_text.substr(start, m_pos - start))),
                   false;
        if (res.ec != std::errc()) return fail_at(v.loc, "invalid number"), false;
        v.kind = JsonValue::Kind::Number;
        v.number = d;
        v.integral = integral;
        return true;
    }
};

}  // namespace

std::optional<JsonValue> parse_json(std::string_view text, JsonError& err, int max_depth) {
    err = {};
    Reader r(text, err, max_depth);
    return r.document();
}

}  // namespace texgraph
