#pragma once
// A minimal streaming JSON writer for the CLI's --json output: it places commas and escapes
// strings, nothing more.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace windfx::cli {

class JsonWriter {
public:
    JsonWriter& beginObject() { return open('{'); }
    JsonWriter& endObject() { return close('}'); }
    JsonWriter& beginArray() { return open('['); }
    JsonWriter& endArray() { return close(']'); }
    JsonWriter& key(std::string_view k)
    {
        separate();
        writeString(k);
        mOut << ':';
        mAfterKey = true;
        return *this;
    }
    JsonWriter& value(std::string_view s)
    {
        separate();
        writeString(s);
        return *this;
    }
    JsonWriter& value(const char* s) { return value(std::string_view(s)); }
    JsonWriter& value(double d)
    {
        separate();
        if (std::isfinite(d)) {
            std::ostringstream os;
            os.precision(17);
            os << d;
            mOut << os.str();
        } else {
            mOut << "null";
        }
        return *this;
    }
    JsonWriter& value(std::int64_t i)
    {
        separate();
        mOut << i;
        return *this;
    }
    JsonWriter& value(std::uint64_t i)
    {
        separate();
        mOut << i;
        return *this;
    }
    JsonWriter& value(bool b)
    {
        separate();
        mOut << (b ? "true" : "false");
        return *this;
    }
    JsonWriter& null()
    {
        separate();
        mOut << "null";
        return *this;
    }
    std::string str() const { return mOut.str(); }

private:
    JsonWriter& open(char c)
    {
        separate();
        mOut << c;
        mFirst.push_back(true);
        return *this;
    }
    JsonWriter& close(char c)
    {
        mOut << c;
        mFirst.pop_back();
        return *this;
    }
    void separate()
    {
        if (mAfterKey) {
            mAfterKey = false;
            return;
        }
        if (!mFirst.empty()) {
            if (!mFirst.back()) mOut << ',';
            mFirst.back() = false;
        }
    }
    void writeString(std::string_view s)
    {
        mOut << '"';
        for (const char c : s) {
            switch (c) {
                case '"':
                    mOut << "\\\"";
                    break;
                case '\\':
                    mOut << "\\\\";
                    break;
                case '\n':
                    mOut << "\\n";
                    break;
                case '\t':
                    mOut << "\\t";
                    break;
                case '\r':
                    mOut << "\\r";
                    break;
                default:
                    if (static_cast<unsigned char>(c) < 0x20) {
                        char buf[8];
                        std::snprintf(buf, sizeof buf, "\\u%04x", c);
                        mOut << buf;
                    } else {
                        mOut << c;
                    }
            }
        }
        mOut << '"';
    }

    std::ostringstream mOut;
    std::vector<bool> mFirst;
    bool mAfterKey = false;
};

}  // namespace windfx::cli
