#include "engine/cache/shard_parts.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <exception>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "core/errors.h"
#include "core/parallel.h"
#include "engine/cache/cache_codecs.h"
#include "engine/cache/density_grid.h"
#include "engine/cache/frame_path.h"
#include "engine/cache/frame_reader.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/up_axis.h"
#include "engine/cache/vdb_file.h"

namespace windfx {

namespace {

constexpr ParticleKind kKinds[] = {ParticleKind::Smoke, ParticleKind::Dust, ParticleKind::Leaves};

std::string exactText(double x)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", x);
    return text;
}

std::string cacheOptionsText(const CacheOptions& c)
{
    std::ostringstream os;
    os << "voxel_size=" << exactText(c.voxelSize) << " points_per_voxel=" << exactText(c.pointsPerVoxel)
       << " up_axis=" << upAxisName(c.upAxis) << " position_codec=" << codecName(c.positionCodec)
       << " velocity_codec=" << codecName(c.velocityCodec) << " color_codec=" << codecName(c.colorCodec)
       << " scalar_codec=" << codecName(c.scalarCodec) << " density_voxel_size=" << exactText(c.densityVoxelSize)
       << " density_scale=" << exactText(c.densityScale) << " density_dust_weight=" << exactText(c.densityDustWeight)
       << " density_radius_scale=" << exactText(c.densityRadiusScale);
    return os.str();
}

CacheOptions parseCacheOptionsText(const std::string& text, const std::string& file)
{
    auto bad = [&](const std::string& what) -> CacheOptions {
        throw InputError(file + ": merge_cache metadata: " + what + " (a part file of another windfx version?)");
    };
    std::map<std::string, std::string> values;
    std::istringstream in(text);
    for (std::string item; in >> item;) {
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos) return bad("\"" + item + "\" is not key=value");
        values[item.substr(0, eq)] = item.substr(eq + 1);
    }
    auto get = [&](const char* key) {
        const auto it = values.find(key);
        if (it == values.end()) bad(std::string("no ") + key);
        return it->second;
    };
    auto number = [&](const char* key) {
        const std::string v = get(key);
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0') bad(std::string(key) + " = \"" + v + "\" is not a number");
        return x;
    };
    CacheOptions c;
    c.voxelSize = number("voxel_size"), c.pointsPerVoxel = number("points_per_voxel");
    const std::string axis = get("up_axis");
    if (axis != "y" && axis != "z") bad("up_axis = \"" + axis + "\"");
    c.upAxis = axis == "y" ? UpAxis::Y : UpAxis::Z;
    const auto position = positionCodecFromName(get("position_codec"));
    const auto velocity = vectorCodecFromName(get("velocity_codec"));
    const auto color = colorCodecFromName(get("color_codec"));
    const auto scalar = scalarCodecFromName(get("scalar_codec"));
    if (!position || !velocity || !color || !scalar) bad("an unknown codec");
    c.positionCodec = *position, c.velocityCodec = *velocity, c.colorCodec = *color, c.scalarCodec = *scalar;
    c.densityVoxelSize = number("density_voxel_size"), c.densityScale = number("density_scale");
    c.densityDustWeight = number("density_dust_weight"), c.densityRadiusScale = number("density_radius_scale");
    return c;
}

// One part read back: its points as the file holds them, each point's kind and the count of each,
// and what its metadata says.
struct Part {
    FrameData frame;
    std::vector<std::uint8_t> kindOf;     // each point's kind, an index in kKinds
    std::array<std::size_t, 3> counts{};  // the part's points of each kind
    bool turns = false, hits = false;     // whether it has orient and w, and the hit attributes
    FrameMetadata metadata;
    std::string shard, cache, emitters, density, substeps;
};

constexpr std::size_t kChunk = 1 << 16;

Part readPart(const std::filesystem::path& path)
{
    const std::string file = path.string();
    Part part;
    part.frame = readFrame(path);
    const FrameData& frame = part.frame;
    auto text = [&](const char* key) {
        for (const auto& [name, value] : frame.frame.extra)
            if (name == key) return value;
        throw InputError(file + ": no \"" + key + "\" metadata: not a part file of a sharded windfx run");
    };
    part.shard = text("shard"), part.cache = text("merge_cache");
    part.emitters = text("merge_emitters"), part.density = text("merge_density");
    if (frame.fileUpAxis != "z") throw InputError(file + ": a part file is written z-up");
    part.metadata = frame.frame;
    part.metadata.extra.clear();
    part.substeps = frame.frame.substeps;
    auto need = [&](const char* name, const char* type) {
        const FrameAttribute* a = frame.attribute(name);
        const std::size_t width = std::string(type) == "quats" ? 4 : std::string(type) == "vec3s" ? 3 : 1;
        if (!a || a->type != type ||
            (std::string(type) == "int64" ? a->integers.size() : a->values.size()) != width * frame.count)
            throw InputError(file + ": no " + type + " attribute " + name +
                             ": not a part file of a sharded windfx run");
    };
    if (frame.count > 0) {
        for (const char* name : {"v", "Cd"}) need(name, "vec3s");
        for (const char* name : {"age", "life", "pscale"}) need(name, "float");
        need("id", "int64");
    }
    part.turns = frame.attribute("orient") != nullptr;
    if (part.turns) need("orient", "quats"), need("w", "vec3s");
    part.hits = frame.attribute("hittime") != nullptr;
    if (part.hits) {
        for (const char* name : {"hitpos", "hitnml", "hitv"}) need(name, "vec3s");
        need("hittime", "float");
    }
    // Each point's kind from its group: the last of the kinds' groups it is in. Chunk by chunk,
    // each chunk counting its points of each kind.
    std::vector<const FrameGroup*> groups;
    for (ParticleKind k : kKinds) groups.push_back(frame.group(std::string(particleKindName(k))));
    const std::size_t chunks = (frame.count + kChunk - 1) / kChunk;
    std::vector<std::array<std::size_t, 3>> perChunk(chunks);
    std::vector<std::uint8_t> kindless(chunks, 0);
    part.kindOf.resize(frame.count);
    forEachChunk(frame.count, kChunk, [&](std::size_t begin, std::size_t end) {
        std::array<std::size_t, 3> c{};
        for (std::size_t n = begin; n < end; ++n) {
            int kind = -1;
            for (int k = 0; k < 3; ++k)
                if (groups[k] && groups[k]->members[n]) kind = k;
            if (kind < 0) {
                kindless[begin / kChunk] = 1;
                kind = 0;
            }
            part.kindOf[n] = static_cast<std::uint8_t>(kind);
            ++c[kind];
        }
        perChunk[begin / kChunk] = c;
    });
    if (std::find(kindless.begin(), kindless.end(), 1) != kindless.end())
        throw InputError(file + ": a point in no kind's group");
    for (const auto& c : perChunk)
        for (int k = 0; k < 3; ++k) part.counts[k] += c[k];
    if (part.counts[2] > 0 && !part.turns) throw InputError(file + ": leaves without orient and w");
    return part;
}

// Frees a column once merged: the merge holds little more than one copy of the frame.
template <class Vector>
void release(Vector& column)
{
    Vector().swap(column);
}

FrameAttribute& attributeOf(FrameData& frame, const char* name)
{
    for (FrameAttribute& a : frame.attributes)
        if (a.name == name) return a;
    throw std::logic_error(std::string("merge: no attribute ") + name);  // readPart checked
}

// The part's points of kind k as a set of their own, in the part's order. A part all of that kind
// hands its columns over (positions and scalars moved, vectors split into components, each of the
// part's columns freed once used); a part of several kinds has its points copied.
ParticleSet setOfKind(Part& part, int k, bool hits)
{
    FrameData& f = part.frame;
    const bool leaves = kKinds[k] == ParticleKind::Leaves;
    ParticleSet set(false, leaves, hits);
    const std::size_t n = part.counts[k];
    const bool whole = n == f.count;
    std::vector<std::uint32_t> picked;  // the part's index of each of the set's points, when not whole
    if (!whole) {
        picked.reserve(n);
        for (std::size_t i = 0; i < f.count; ++i)
            if (part.kindOf[i] == k) picked.push_back(static_cast<std::uint32_t>(i));
    }
    auto from = [&](std::size_t i) { return whole ? i : std::size_t(picked[i]); };
    auto scalar = [&](Column<float>& to, Column<float>& column) {
        if (whole) {
            to = std::move(column);
            return;
        }
        to.resize(n);
        forEachChunk(n, kChunk, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) to[i] = column[picked[i]];
        });
    };
    auto vector = [&](Column<float>& x, Column<float>& y, Column<float>& z, const char* name) {
        Column<float>& column = attributeOf(f, name).values;
        x.resize(n), y.resize(n), z.resize(n);
        forEachChunk(n, kChunk, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const std::size_t j = from(i);
                x[i] = column[3 * j], y[i] = column[3 * j + 1], z[i] = column[3 * j + 2];
            }
        });
        if (whole) release(column);
    };
    scalar(set.px, f.x), scalar(set.py, f.y), scalar(set.pz, f.z);
    vector(set.vx, set.vy, set.vz, "v");
    vector(set.cr, set.cg, set.cb, "Cd");
    scalar(set.age, attributeOf(f, "age").values);
    scalar(set.life, attributeOf(f, "life").values);
    scalar(set.pscale, attributeOf(f, "pscale").values);
    Column<std::int64_t>& ids = attributeOf(f, "id").integers;
    if (whole) {
        set.id = std::move(ids);
    } else {
        set.id.resize(n);
        for (std::size_t i = 0; i < n; ++i) set.id[i] = ids[picked[i]];
    }
    if (leaves) {
        Column<float>& orient = attributeOf(f, "orient").values;  // x y z w
        set.qw.resize(n), set.qx.resize(n), set.qy.resize(n), set.qz.resize(n);
        forEachChunk(n, kChunk, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const float* q = &orient[4 * from(i)];
                set.qw[i] = q[3], set.qx[i] = q[0], set.qy[i] = q[1], set.qz[i] = q[2];
            }
        });
        vector(set.wx, set.wy, set.wz, "w");
    }
    if (hits) {
        vector(set.hitpx, set.hitpy, set.hitpz, "hitpos");
        vector(set.hitnx, set.hitny, set.hitnz, "hitnml");
        vector(set.hitvx, set.hitvy, set.hitvz, "hitv");
        scalar(set.hittime, attributeOf(f, "hittime").values);
    }
    return set;
}

// The smallest id held twice by the sets, if any. Ids are an emitter's number above bit 40 and
// its birth index below (emitters/births.h): a bitmap over each emitter's span of indices finds a
// repeat in one parallel pass; sets too sparse for one are sorted instead.
std::optional<std::int64_t> repeatedId(const std::vector<ParticleSet>& sets)
{
    std::size_t total = 0;
    for (const ParticleSet& s : sets) total += s.size();
    constexpr int kShift = 40;
    std::map<std::int64_t, std::pair<std::int64_t, std::int64_t>> spans;  // emitter → [lo, hi]
    for (const ParticleSet& s : sets) {
        for (std::int64_t id : s.id) {
            auto [it, fresh] = spans.try_emplace(id >> kShift, id, id);
            if (!fresh)
                it->second.first = std::min(it->second.first, id), it->second.second = std::max(it->second.second, id);
        }
    }
    std::uint64_t bits = 0;
    for (const auto& [e, span] : spans) bits += static_cast<std::uint64_t>(span.second - span.first) + 1;
    if (bits <= 64 * static_cast<std::uint64_t>(total) + 65536) {
        std::map<std::int64_t, std::uint64_t> firstBit;
        std::uint64_t at = 0;
        for (const auto& [e, span] : spans)
            firstBit[e] = at, at += static_cast<std::uint64_t>(span.second - span.first) + 1;
        std::vector<std::uint64_t> words((bits + 63) / 64, 0);
        std::atomic<bool> seen{false};
        for (const ParticleSet& s : sets) {
            // The emitters of a chunk are few: the last one's offset is kept.
            forEachChunk(s.size(), kChunk, [&](std::size_t begin, std::size_t end) {
                std::int64_t emitter = -1;
                std::uint64_t base = 0;
                std::int64_t lo = 0;
                for (std::size_t i = begin; i < end; ++i) {
                    const std::int64_t id = s.id[i];
                    if ((id >> kShift) != emitter) {
                        emitter = id >> kShift;
                        base = firstBit.at(emitter), lo = spans.at(emitter).first;
                    }
                    const std::uint64_t bit = base + static_cast<std::uint64_t>(id - lo);
                    const std::uint64_t mask = std::uint64_t(1) << (bit % 64);
                    if (std::atomic_ref<std::uint64_t>(words[bit / 64]).fetch_or(mask, std::memory_order_relaxed) &
                        mask)
                        seen.store(true, std::memory_order_relaxed);
                }
            });
        }
        if (!seen.load()) return std::nullopt;
    }
    // A repeat, or ids too sparse for a bitmap: the smallest repeated id from the sorted ids.
    std::vector<std::int64_t> ids;
    ids.reserve(total);
    for (const ParticleSet& s : sets) ids.insert(ids.end(), s.id.begin(), s.id.end());
    std::sort(ids.begin(), ids.end());
    const auto twice = std::adjacent_find(ids.begin(), ids.end());
    if (twice == ids.end()) return std::nullopt;
    return *twice;
}

// "smoke:4 dust:6" of every part: each kind's most steps.
std::string mostSubsteps(const std::vector<std::string>& parts)
{
    std::vector<std::pair<std::string, int>> most;
    for (const std::string& text : parts) {
        std::istringstream in(text);
        for (std::string item; in >> item;) {
            const std::size_t colon = item.find(':');
            if (colon == std::string::npos) continue;
            const std::string kind = item.substr(0, colon);
            const int steps = std::atoi(item.c_str() + colon + 1);
            auto it = std::find_if(most.begin(), most.end(), [&](const auto& m) { return m.first == kind; });
            if (it == most.end())
                most.emplace_back(kind, steps);
            else
                it->second = std::max(it->second, steps);
        }
    }
    std::string out;
    for (const auto& [kind, steps] : most) out += (out.empty() ? "" : " ") + kind + ":" + std::to_string(steps);
    return out;
}

}  // namespace

CacheOptions partCacheOptions(const CacheOptions& run)
{
    CacheOptions part = run;
    part.upAxis = UpAxis::Z;
    part.positionCodec = PositionCodec::Float;
    part.velocityCodec = VectorCodec::Float;
    part.colorCodec = ColorCodec::Float;
    part.scalarCodec = ScalarCodec::Float;
    part.exactPositions = true;
    if (part.voxelSize > 0.0) part.voxelSize = std::exp2(std::round(std::log2(part.voxelSize)));
    return part;
}

std::vector<std::pair<std::string, std::string>> partMetadata(Shard shard, const CacheOptions& run,
                                                              const std::vector<std::string>& emitterNames,
                                                              bool density)
{
    std::string emitters;
    for (const std::string& name : emitterNames) emitters += (emitters.empty() ? "" : " ") + name;
    return {{"shard", std::to_string(shard.rank) + "/" + std::to_string(shard.count)},
            {"merge_cache", cacheOptionsText(run)},
            {"merge_emitters", emitters},
            {"merge_density", density ? "1" : "0"}};
}

MergedFrame mergeFrame(const std::string& pattern, std::int64_t frame)
{
    initializeOpenVdb();
    MergedFrame merged;
    merged.frame = frame;
    // The first part says how many there are; every other must agree.
    const std::string whole = expandFramePattern(pattern, frame);
    std::uint32_t count = 0;
    {
        const std::filesystem::path p(whole);
        const std::filesystem::path folder = p.parent_path().empty() ? "." : p.parent_path();
        const std::string first =
            std::filesystem::path(expandFramePattern(partFramePattern(pattern, 0, 1), frame)).filename().string();
        // "name.0001.part-0-of-1.vdb" → the prefix and suffix around "1" of "-of-1".
        const std::size_t of = first.rfind("-of-1");
        const std::string prefix = first.substr(0, of + 4), suffix = first.substr(of + 5);
        std::error_code ec;
        for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
            const std::string name = entry.path().filename().string();
            if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
                name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
                continue;
            const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
            if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
            count = std::max(count, static_cast<std::uint32_t>(std::stoul(digits)));
        }
        if (count == 0) throw InputError(whole + ": no part files of this frame (" + prefix + "N" + suffix + ")");
    }
    // The parts are read side by side; an error is reported for the lowest part that has one.
    std::vector<Part> read(count);
    std::vector<std::exception_ptr> failures(count);
    forEachIndex(0, count, [&](std::size_t r) {
        try {
            read[r] = readPart(expandFramePattern(partFramePattern(pattern, r, count), frame));
        } catch (...) {
            failures[r] = std::current_exception();
        }
    });
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
    std::vector<Part> parts;
    for (std::uint32_t r = 0; r < count; ++r) {
        const std::filesystem::path file = expandFramePattern(partFramePattern(pattern, r, count), frame);
        Part part = std::move(read[r]);
        const std::string expected = std::to_string(r) + "/" + std::to_string(count);
        if (part.shard != expected)
            throw InputError(file.string() + ": its shard metadata says " + part.shard + ", not " + expected);
        if (part.metadata.frame != frame)
            throw InputError(file.string() + ": holds frame " + std::to_string(part.metadata.frame));
        if (!parts.empty()) {
            const Part& a = parts.front();
            if (part.cache != a.cache || part.emitters != a.emitters || part.density != a.density ||
                part.metadata.preset != a.metadata.preset || part.metadata.seed != a.metadata.seed ||
                part.metadata.time != a.metadata.time || part.metadata.fps != a.metadata.fps)
                throw InputError(file.string() + ": a part of another run than " + merged.partFiles.front().string() +
                                 " (preset, seed, time or cache options differ)");
        }
        merged.partFiles.push_back(file);
        parts.push_back(std::move(part));
    }
    struct {
        std::string emitters, density;
        FrameMetadata metadata;
    } const first{parts.front().emitters, parts.front().density, parts.front().metadata};
    const CacheOptions options = parseCacheOptionsText(parts.front().cache, merged.partFiles.front().string());

    // Each kind's particles of every part, part after part: the points of the whole run's frame
    // (every point is the whole run's; only their order within a voxel differs).
    std::vector<std::string> substeps;
    for (const Part& p : parts) substeps.push_back(p.substeps);
    const std::string steps = mostSubsteps(substeps);  // names every kind of the run
    // A part with no points has no attributes to say whether the run kept hits; the others do.
    std::optional<bool> hits;
    for (const Part& p : parts) {
        if (p.frame.count == 0) continue;
        if (hits && *hits != p.hits)
            throw InputError(whole + ": some of its parts have hit attributes and some do not (parts of two runs?)");
        hits = p.hits;
    }
    std::array<std::size_t, 3> totals{};
    for (const Part& p : parts)
        for (int k = 0; k < 3; ++k) totals[k] += p.counts[k];
    for (std::size_t t : totals)
        if (t > std::numeric_limits<std::uint32_t>::max())
            throw InputError(whole + ": more than 2³² points of one kind");
    // A set per kind and part, kind after kind and in each the parts in turn: the writer numbers the
    // sets' points one set after another, so the frame holds each kind's points of every part in turn.
    std::vector<ParticleSet> sets;
    FrameGroups groups;
    for (int k = 0; k < 3; ++k) {
        const bool named = steps.find(std::string(particleKindName(kKinds[k])) + ":") != std::string::npos;
        if (totals[k] == 0 && !named) continue;
        const std::size_t before = sets.size();
        for (Part& p : parts)
            if (p.counts[k] > 0) sets.push_back(setOfKind(p, k, hits.value_or(false)));
        // A kind the run had with no points now keeps its group.
        if (sets.size() == before) sets.emplace_back(false, kKinds[k] == ParticleKind::Leaves, hits.value_or(false));
        groups.setNames.resize(sets.size(), std::string(particleKindName(kKinds[k])));
    }
    parts.clear();
    if (const std::optional<std::int64_t> id = repeatedId(sets))
        throw InputError(whole + ": particle id " + std::to_string(*id) + " is in two parts");
    for (const ParticleSet& s : sets) merged.points += s.size();
    std::istringstream names(first.emitters);
    for (std::string name; names >> name;) groups.emitterNames.push_back(name);

    FrameMetadata metadata = first.metadata;
    metadata.substeps = steps;
    std::vector<const ParticleSet*> pointers;
    for (const ParticleSet& s : sets) pointers.push_back(&s);
    writeFrame(whole, pointers, metadata, options, &groups);
    merged.written.push_back(whole);
    if (first.density == "1") {
        std::vector<DensitySource> sources;
        for (std::size_t i = 0; i < sets.size(); ++i) {
            const std::string& kind = groups.setNames[i];
            sources.push_back({&sets[i], kind == "smoke"  ? ParticleKind::Smoke
                                         : kind == "dust" ? ParticleKind::Dust
                                                          : ParticleKind::Leaves});
        }
        const std::string density = expandFramePattern(derivedFramePattern(pattern, "density"), frame);
        writeDensityFrame(density, sources, metadata, options);
        merged.written.push_back(density);
    }
    merged.parts = count;
    return merged;
}

std::vector<std::int64_t> framesWithParts(const std::string& pattern)
{
    checkFramePattern(pattern);
    const std::filesystem::path p(pattern);
    const std::string folder = p.parent_path().string();
    if (folder.find('#') != std::string::npos) {
        throw InputError(pattern + ": the frame number names a folder; give the frames to merge with --frames");
    }
    // The part pattern as a regular expression: the '#' run is digits, R and N are numbers.
    const std::string name = std::filesystem::path(partFramePattern(pattern, 0, 1)).filename().string();
    std::string expression;
    for (std::size_t i = 0; i < name.size(); ++i) {
        const char c = name[i];
        if (c == '#') {
            expression += "([0-9]+)";
            while (i + 1 < name.size() && name[i + 1] == '#') ++i;
        } else if (name.compare(i, 12, ".part-0-of-1") == 0) {
            expression += "\\.part-[0-9]+-of-[0-9]+";
            i += 11;
        } else {
            if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) expression += '\\';
            expression += c;
        }
    }
    const std::regex re(expression);
    std::set<std::int64_t> frames;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(folder.empty() ? "." : folder, ec)) {
        std::smatch m;
        const std::string file = entry.path().filename().string();
        if (std::regex_match(file, m, re)) frames.insert(std::stoll(m[1].str()));
    }
    return {frames.begin(), frames.end()};
}

}  // namespace windfx
