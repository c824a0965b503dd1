// windfx inspect: what a cache file holds — grids, point counts, attributes with their codecs,
// groups, bounds and file metadata — or one line per file of a folder; with --check, the report of
// checkCache (engine/cache/cache_check.h) on a folder or a file. Text or JSON.
#include <cstdio>
#include <filesystem>
#include <set>

#include "core/errors.h"
#include "engine/cache/cache_check.h"
#include "engine/cache/cache_sequence.h"
#include "engine/cache/file_inspection.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"

namespace windfx::cli {

namespace {

void printText(const CacheFileInfo& info)
{
    std::printf("%s (%ju bytes)\n", info.path.c_str(), info.bytes);
    std::printf("metadata:\n");
    for (const MetadataEntry& m : info.metadata) {
        std::printf("  %-16s %-8s %s\n", m.name.c_str(), m.type.c_str(), m.value.c_str());
    }
    for (const GridInfo& g : info.grids) {
        std::printf("grid \"%s\" (%s), voxel size %g m", g.name.c_str(), g.type.c_str(), g.voxelSize);
        if (g.type == "PointDataGrid") std::printf(", %ju points", static_cast<std::uintmax_t>(g.pointCount));
        std::printf("\n");
        for (const AttributeInfo& a : g.attributes) {
            std::printf("  attribute %-8s %-8s codec %s\n", a.name.c_str(), a.type.c_str(), a.codec.c_str());
        }
        for (const std::string& group : g.groups) std::printf("  group %s\n", group.c_str());
        if (g.hasBounds) {
            std::printf("  bounds (%g, %g, %g) .. (%g, %g, %g) m\n", g.boundsMin[0], g.boundsMin[1], g.boundsMin[2],
                        g.boundsMax[0], g.boundsMax[1], g.boundsMax[2]);
        }
    }
}

void printJson(const CacheFileInfo& info)
{
    JsonWriter j;
    j.beginObject().key("path").value(info.path).key("bytes").value(static_cast<std::uint64_t>(info.bytes));
    j.key("metadata").beginObject();
    for (const MetadataEntry& m : info.metadata)
        j.key(m.name).beginObject().key("type").value(m.type).key("value").value(m.value).endObject();
    j.endObject().key("grids").beginArray();
    for (const GridInfo& g : info.grids) {
        j.beginObject().key("name").value(g.name).key("type").value(g.type).key("voxel_size").value(g.voxelSize);
        j.key("points").value(g.pointCount).key("attributes").beginArray();
        for (const AttributeInfo& a : g.attributes) {
            j.beginObject().key("name").value(a.name).key("type").value(a.type).key("codec").value(a.codec).endObject();
        }
        j.endArray().key("groups").beginArray();
        for (const std::string& group : g.groups) j.value(group);
        j.endArray();
        if (g.hasBounds) {
            j.key("bounds").beginObject().key("min").beginArray();
            for (double v : g.boundsMin) j.value(v);
            j.endArray().key("max").beginArray();
            for (double v : g.boundsMax) j.value(v);
            j.endArray().endObject();
        }
        j.endObject();
    }
    j.endArray().endObject();
    std::printf("%s\n", j.str().c_str());
}

// ---- --check ------------------------------------------------------------------------------

std::string describeSequence(const SequenceSummary& s)
{
    std::string line = s.pattern + ":";
    if (s.first && s.last && *s.first != *s.last) {
        line += " frames " + std::to_string(*s.first) + "-" + std::to_string(*s.last);
    } else if (s.first) {
        line += " frame " + std::to_string(*s.first);
    }
    line += " (" + std::to_string(s.files) + (s.files == 1 ? " file)" : " files)");
    if (s.points) {
        line += ", " + std::to_string(s.minPoints) +
                (s.minPoints == s.maxPoints ? "" : "-" + std::to_string(s.maxPoints)) + " points";
    }
    if (!s.grids.empty()) {
        line += ", grids";
        for (const std::string& g : s.grids) line += " " + g;
    }
    return line;
}

void printCheckText(const CacheCheckReport& report)
{
    for (const SequenceSummary& s : report.sequences) std::printf("%s\n", describeSequence(s).c_str());
    for (const CacheIssue& p : report.problems) std::printf("%s\n", p.describe().c_str());
    for (const CacheIssue& w : report.warnings) {
        CacheIssue marked = w;
        marked.message = "warning: " + w.message;
        std::printf("%s\n", marked.describe().c_str());
    }
    std::printf("%s\n", report.summary().c_str());
}

void issuesJson(JsonWriter& j, const std::vector<CacheIssue>& issues)
{
    j.beginArray();
    for (const CacheIssue& i : issues) {
        j.beginObject().key("file").value(i.file).key("frame");
        i.frame ? j.value(*i.frame) : j.null();
        j.key("check").value(i.check).key("message").value(i.message).endObject();
    }
    j.endArray();
}

void printCheckJson(const CacheCheckReport& report)
{
    JsonWriter j;
    j.beginObject().key("path").value(report.path).key("valid").value(report.valid());
    j.key("frames").value(static_cast<std::uint64_t>(report.frames)).key("summary").value(report.summary());
    j.key("sequences").beginArray();
    for (const SequenceSummary& s : report.sequences) {
        j.beginObject().key("pattern").value(s.pattern).key("first");
        s.first ? j.value(*s.first) : j.null();
        j.key("last");
        s.last ? j.value(*s.last) : j.null();
        j.key("files").value(static_cast<std::uint64_t>(s.files)).key("points");
        if (s.points) {
            j.beginObject().key("min").value(s.minPoints).key("max").value(s.maxPoints).endObject();
        } else {
            j.null();
        }
        j.key("grids").beginArray();
        for (const std::string& g : s.grids) j.value(g);
        j.endArray().endObject();
    }
    j.endArray().key("problems");
    issuesJson(j, report.problems);
    j.key("warnings");
    issuesJson(j, report.warnings);
    j.endObject();
    std::printf("%s\n", j.str().c_str());
}

int checkCommand(const InspectOptions& options)
{
    const CacheCheckReport report = checkCache(options.path);
    options.json ? printCheckJson(report) : printCheckText(report);
    if (report.valid()) return 0;
    std::fflush(stdout);
    std::fprintf(
        stderr, "windfx: error: %s: the cache check found %s\n", options.path.c_str(),
        (std::to_string(report.problems.size()) + (report.problems.size() == 1 ? " problem" : " problems")).c_str());
    return 1;
}

// ---- A folder without --check: one line per file -----------------------------------------

struct ListedFile {
    std::optional<std::int64_t> frame;
    std::string path;
    std::optional<CacheFileInfo> info;  // none when unreadable
    std::string error;
};

int listFolder(const InspectOptions& options)
{
    const CacheFolder folder = scanCacheFolder(options.path);
    if (folder.sequences.empty()) throw InputError(options.path + ": no .vdb files in the folder");
    std::vector<ListedFile> files;
    for (const CacheSequence& s : folder.sequences) {
        for (const SequenceFrame& f : s.frames) {
            ListedFile listed{f.frame, f.path.string(), std::nullopt, ""};
            try {
                listed.info = inspectCacheFile(f.path);
            } catch (const InputError& e) {
                listed.error = e.what();
            }
            files.push_back(std::move(listed));
        }
    }
    std::size_t unreadable = 0;
    if (options.json) {
        JsonWriter j;
        j.beginObject().key("path").value(options.path).key("files").beginArray();
        for (const ListedFile& f : files) {
            j.beginObject().key("path").value(f.path).key("frame");
            f.frame ? j.value(*f.frame) : j.null();
            if (f.info) {
                j.key("bytes").value(static_cast<std::uint64_t>(f.info->bytes)).key("grids").beginArray();
                for (const GridInfo& g : f.info->grids) {
                    j.beginObject().key("name").value(g.name).key("type").value(g.type);
                    j.key("points").value(g.pointCount).endObject();
                }
                j.endArray();
            } else {
                j.key("error").value(f.error);
            }
            j.endObject();
            unreadable += !f.info;
        }
        j.endArray().endObject();
        std::printf("%s\n", j.str().c_str());
    } else {
        for (const ListedFile& f : files) {
            if (!f.info) {
                std::printf("%s  unreadable: %s\n", f.path.c_str(), f.error.c_str());
                ++unreadable;
                continue;
            }
            std::uint64_t points = 0;
            std::string grids;
            for (const GridInfo& g : f.info->grids)
                points += g.pointCount, grids += (grids.empty() ? "" : ",") + g.name;
            std::printf("%s  frame %s  %ju points  grids %s  %ju bytes\n", f.path.c_str(),
                        f.frame ? std::to_string(*f.frame).c_str() : "-", static_cast<std::uintmax_t>(points),
                        grids.empty() ? "-" : grids.c_str(), static_cast<std::uintmax_t>(f.info->bytes));
        }
        std::printf("%zu file%s in %zu sequence%s%s\n", files.size(), files.size() == 1 ? "" : "s",
                    folder.sequences.size(), folder.sequences.size() == 1 ? "" : "s",
                    folder.temporaries.empty() ? "" : "; stale temporaries of killed writes (see --check)");
    }
    if (unreadable == 0) return 0;
    std::fflush(stdout);
    std::fprintf(stderr, "windfx: error: %s: %zu unreadable file(s) (see windfx inspect %s --check)\n",
                 options.path.c_str(), unreadable, options.path.c_str());
    return 1;
}

}  // namespace

int inspectCommand(const InspectOptions& options)
{
    if (options.check) return checkCommand(options);
    std::error_code ec;
    if (std::filesystem::is_directory(options.path, ec)) return listFolder(options);
    const CacheFileInfo info = inspectCacheFile(options.path);
    options.json ? printJson(info) : printText(info);
    return 0;
}

}  // namespace windfx::cli
