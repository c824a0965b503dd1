#include "engine/cache/vdb_file_check.h"

#include <cstdint>
#include <fstream>
#include <string>

#include "core/errors.h"

namespace windfx {

namespace {

constexpr std::int64_t kVdbMagic = 0x56444220;  // " BDV"
constexpr std::uint32_t kUuidVersion = 218, kInstancingVersion = 216, kOffsetsVersion = 212;
constexpr std::uint32_t kLibraryVersion = 211, kSelectiveCompressionVersion = 220, kNodeMaskCompressionVersion = 222;

class LayoutReader {
public:
    LayoutReader(const std::filesystem::path& path) : mPath(path), mIn(path, std::ios::binary)
    {
        if (!mIn) fail("cannot open it");
        std::error_code ec;
        mSize = static_cast<std::uint64_t>(std::filesystem::file_size(path, ec));
    }
    template <class T>
    T value()
    {
        T v{};
        if (!mIn.read(reinterpret_cast<char*>(&v), sizeof v)) fail("truncated");
        return v;
    }
    void skip(std::uint64_t bytes)
    {
        if (bytes > mSize || static_cast<std::uint64_t>(mIn.tellg()) + bytes > mSize) fail("truncated");
        mIn.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    }
    std::string string()
    {
        const auto n = value<std::uint32_t>();
        if (n > mSize) fail("truncated");
        std::string s(n, '\0');
        if (n > 0 && !mIn.read(s.data(), n)) fail("truncated");
        return s;
    }
    void seek(std::uint64_t position)
    {
        if (position > mSize) fail("truncated");
        mIn.seekg(static_cast<std::streamoff>(position));
    }
    std::uint64_t size() const { return mSize; }
    struct Problem {
        std::string why;
    };
    [[noreturn]] void fail(const std::string& why) const { throw Problem{why}; }

private:
    std::filesystem::path mPath;
    std::ifstream mIn;
    std::uint64_t mSize = 0;
};

}  // namespace

namespace {

void readLayout(const std::filesystem::path& path)
{
    LayoutReader in(path);
    if (in.value<std::int64_t>() != kVdbMagic) in.fail("no VDB magic number");
    const auto version = in.value<std::uint32_t>();
    if (version >= kLibraryVersion) in.skip(8);  // library major and minor
    bool offsets = false;
    if (version >= kOffsetsVersion) offsets = in.value<char>() != 0;
    if (version >= kSelectiveCompressionVersion && version < kNodeMaskCompressionVersion) in.skip(1);
    in.skip(version >= kUuidVersion ? 36 : 16);  // the file's UUID
    const auto entries = in.value<std::int32_t>();
    for (std::int32_t i = 0; i < entries; ++i) {
        in.string();                         // name
        in.string();                         // type
        in.skip(in.value<std::uint32_t>());  // value
    }
    if (!offsets) return;
    const auto grids = in.value<std::int32_t>();
    if (grids < 0) in.fail("a negative grid count");
    for (std::int32_t g = 0; g < grids; ++g) {
        const std::string name = in.string();
        in.string();                                     // grid type
        if (version >= kInstancingVersion) in.string();  // instance parent
        in.value<std::int64_t>();                        // grid position
        in.value<std::int64_t>();                        // block position
        const auto end = in.value<std::int64_t>();
        if (end < 0 || static_cast<std::uint64_t>(end) > in.size()) {
            in.fail("truncated: grid \"" + name + "\" ends at byte " + std::to_string(end) + " of " +
                    std::to_string(in.size()));
        }
        in.seek(static_cast<std::uint64_t>(end));
    }
}

}  // namespace

std::optional<std::string> vdbFileLayoutProblem(const std::filesystem::path& path)
{
    try {
        readLayout(path);
    } catch (const LayoutReader::Problem& p) {
        return p.why;
    }
    return std::nullopt;
}

void checkVdbFileIsWhole(const std::filesystem::path& path)
{
    if (const auto why = vdbFileLayoutProblem(path))
        throw InputError(path.string() + ": not a readable VDB file: " + *why);
}

}  // namespace windfx
