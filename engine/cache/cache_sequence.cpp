#include "engine/cache/cache_sequence.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <regex>
#include <utility>

#include "core/errors.h"

namespace windfx {

namespace fs = std::filesystem;

namespace {

bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

bool endsWith(const std::string& s, const std::string& tail)
{
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// `.NAME.tmp-PID` → NAME and PID, the name temporaryPathFor (atomic_file.h) gives a file being written.
std::optional<std::pair<std::string, std::int64_t>> parseTemporaryName(const std::string& name)
{
    const std::size_t tmp = name.rfind(".tmp-");
    if (name.size() < 2 || name[0] != '.' || tmp == std::string::npos || tmp <= 1) return std::nullopt;
    const std::string pid = name.substr(tmp + 5);
    if (pid.empty() || pid.size() > 18 || !std::all_of(pid.begin(), pid.end(), isDigit)) return std::nullopt;
    return std::pair{name.substr(1, tmp - 1), std::stoll(pid)};
}

}  // namespace

// Where a sharded run's ".part-R-of-N" tag starts in a name (engine/cache/frame_path.h), or npos.
std::size_t partTag(const std::string& name)
{
    static const std::regex tag(R"(\.part-[0-9]+-of-[0-9]+(\.[^.]*)?$)");
    std::smatch m;
    return std::regex_search(name, m, tag) ? static_cast<std::size_t>(m.position(0)) : std::string::npos;
}

FrameName parseFrameName(const std::string& fileName)
{
    FrameName n;
    // A part file's frame number is the run before its part tag: s.0012.part-1-of-3.vdb is frame 12.
    const std::size_t tag = partTag(fileName);
    std::size_t end = tag == std::string::npos ? fileName.size() : tag;
    while (end > 0 && !isDigit(fileName[end - 1])) --end;
    std::size_t begin = end;
    while (begin > 0 && isDigit(fileName[begin - 1])) --begin;
    // More than 18 digits does not fit an int64: such a name is not a frame number.
    if (end == 0 || end - begin > 18) {
        n.prefix = fileName;
        return n;
    }
    n.prefix = fileName.substr(0, begin);
    n.suffix = fileName.substr(end);
    n.digits = static_cast<int>(end - begin);
    n.frame = std::stoll(fileName.substr(begin, end - begin));
    return n;
}

fs::path CacheSequence::pattern() const
{
    return folder / (prefix + std::string(static_cast<std::size_t>(padding), '#') + suffix);
}

fs::path CacheSequence::framePath(std::int64_t frame) const
{
    if (!numbered()) return folder / prefix;
    std::string digits = std::to_string(frame);
    if (static_cast<int>(digits.size()) < padding) digits.insert(0, padding - digits.size(), '0');
    return folder / (prefix + digits + suffix);
}

CacheFolder scanCacheFolder(const fs::path& folder)
{
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw InputError(folder.string() + ": not a folder");
    // (prefix, suffix) → sequence: the padding may differ between frames (smoke.9999, smoke.10000).
    std::map<std::pair<std::string, std::string>, CacheSequence> numbered;
    CacheFolder result;
    fs::directory_iterator it(folder, ec);
    if (ec) throw InputError(folder.string() + ": cannot list the folder: " + ec.message());
    for (const fs::directory_entry& entry : it) {
        const std::string name = entry.path().filename().string();
        if (!entry.is_regular_file(ec)) continue;
        if (name[0] == '.') {
            if (auto temporary = parseTemporaryName(name)) {
                result.temporaries.push_back(
                    {folder / name, temporary->first, temporary->second, parseFrameName(temporary->first).frame});
            }
            continue;
        }
        if (!endsWith(name, ".vdb")) continue;
        const FrameName n = parseFrameName(name);
        if (!n.frame) {
            result.sequences.push_back({folder, name, "", 0, {{std::nullopt, folder / name}}});
            continue;
        }
        CacheSequence& s = numbered[{n.prefix, n.suffix}];
        if (s.frames.empty()) s.folder = folder, s.prefix = n.prefix, s.suffix = n.suffix, s.padding = n.digits;
        s.padding = std::min(s.padding, n.digits);
        s.frames.push_back({n.frame, folder / name});
    }
    for (auto& [key, s] : numbered) {
        std::sort(s.frames.begin(), s.frames.end(), [](const SequenceFrame& a, const SequenceFrame& b) {
            return a.frame != b.frame ? *a.frame < *b.frame : a.path < b.path;
        });
        result.sequences.push_back(std::move(s));
    }
    std::sort(result.sequences.begin(), result.sequences.end(),
              [](const CacheSequence& a, const CacheSequence& b) { return a.pattern() < b.pattern(); });
    std::sort(result.temporaries.begin(), result.temporaries.end(),
              [](const StaleTemporary& a, const StaleTemporary& b) { return a.path < b.path; });
    return result;
}

CacheSequence sequenceOfFile(const fs::path& file)
{
    const FrameName n = parseFrameName(file.filename().string());
    return {file.parent_path(), n.prefix, n.suffix, n.digits, {{n.frame, file}}};
}

}  // namespace windfx
