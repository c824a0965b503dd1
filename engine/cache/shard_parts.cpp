#include "engine/cache/shard_parts.h"

#include <algorithm>
#include <cstdio>
#include <exception>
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

// One part read back: its particles by kind, and what its metadata says.
struct Part {
    std::map<ParticleKind, ParticleSet> sets;
    FrameMetadata metadata;
    std::string shard, cache, emitters, density, substeps;
};

Part readPart(const std::filesystem::path& path)
{
    const std::string file = path.string();
    const FrameData frame = readFrame(path);
    auto text = [&](const char* key) {
        for (const auto& [name, value] : frame.frame.extra)
            if (name == key) return value;
        throw InputError(file + ": no \"" + key + "\" metadata: not a part file of a sharded windfx run");
    };
    Part part;
    part.shard = text("shard"), part.cache = text("merge_cache");
    part.emitters = text("merge_emitters"), part.density = text("merge_density");
    if (frame.fileUpAxis != "z") throw InputError(file + ": a part file is written z-up");
    part.metadata = frame.frame;
    part.metadata.extra.clear();
    part.substeps = frame.frame.substeps;
    auto column = [&](const char* name, const char* type) -> const FrameAttribute& {
        const FrameAttribute* a = frame.attribute(name);
        if (!a || a->type != type)
            throw InputError(file + ": no " + type + " attribute " + name +
                             ": not a part file of a sharded windfx run");
        return *a;
    };
    const FrameAttribute &v = column("v", "vec3s"), &Cd = column("Cd", "vec3s"), &id = column("id", "int64");
    const FrameAttribute &age = column("age", "float"), &life = column("life", "float");
    const FrameAttribute& pscale = column("pscale", "float");
    const bool turns = frame.attribute("orient") != nullptr;
    const FrameAttribute* orient = turns ? &column("orient", "quats") : nullptr;
    const FrameAttribute* w = turns ? &column("w", "vec3s") : nullptr;
    const bool hits = frame.attribute("hittime") != nullptr;
    const FrameAttribute* hitpos = hits ? &column("hitpos", "vec3s") : nullptr;
    const FrameAttribute* hitnml = hits ? &column("hitnml", "vec3s") : nullptr;
    const FrameAttribute* hitv = hits ? &column("hitv", "vec3s") : nullptr;
    const FrameAttribute* hittime = hits ? &column("hittime", "float") : nullptr;
    // Each point's kind from its group: the last of the kinds' groups it is in.
    std::vector<std::pair<ParticleKind, const FrameGroup*>> groups;
    for (ParticleKind k : kKinds)
        if (const FrameGroup* g = frame.group(std::string(particleKindName(k)))) groups.emplace_back(k, g);
    std::vector<ParticleKind> kindOf(frame.count);
    std::map<ParticleKind, std::size_t> counts;
    for (std::size_t n = 0; n < frame.count; ++n) {
        std::optional<ParticleKind> kind;
        for (const auto& [k, g] : groups)
            if (g->members[n]) kind = k;
        if (!kind) throw InputError(file + ": a point in no kind's group");
        kindOf[n] = *kind;
        ++counts[*kind];
    }
    for (const auto& [k, n] : counts) {
        ParticleSet& s = part.sets.try_emplace(k, false, k == ParticleKind::Leaves, hits).first->second;
        if (s.tracksRotation() && !turns) throw InputError(file + ": leaves without orient and w");
        s.resize(n);
    }
    std::map<ParticleKind, std::size_t> filled;
    for (std::size_t n = 0; n < frame.count; ++n) {
        ParticleSet& s = part.sets.at(kindOf[n]);
        const std::size_t i = filled[kindOf[n]]++;
        s.px[i] = frame.x[n], s.py[i] = frame.y[n], s.pz[i] = frame.z[n];
        s.vx[i] = v.values[3 * n], s.vy[i] = v.values[3 * n + 1], s.vz[i] = v.values[3 * n + 2];
        s.cr[i] = Cd.values[3 * n], s.cg[i] = Cd.values[3 * n + 1], s.cb[i] = Cd.values[3 * n + 2];
        s.age[i] = age.values[n], s.life[i] = life.values[n], s.pscale[i] = pscale.values[n];
        s.id[i] = id.integers[n];
        s.emitter[i] = static_cast<std::uint16_t>(static_cast<std::uint64_t>(s.id[i]) >> 40);
        if (s.tracksRotation()) {
            const float* q = &orient->values[4 * n];  // x y z w
            s.qw[i] = q[3], s.qx[i] = q[0], s.qy[i] = q[1], s.qz[i] = q[2];
            s.wx[i] = w->values[3 * n], s.wy[i] = w->values[3 * n + 1], s.wz[i] = w->values[3 * n + 2];
        }
        if (hits) {
            const float *at = &hitpos->values[3 * n], *nml = &hitnml->values[3 * n], *hv = &hitv->values[3 * n];
            s.hitpx[i] = at[0], s.hitpy[i] = at[1], s.hitpz[i] = at[2];
            s.hitnx[i] = nml[0], s.hitny[i] = nml[1], s.hitnz[i] = nml[2];
            s.hitvx[i] = hv[0], s.hitvy[i] = hv[1], s.hitvz[i] = hv[2];
            s.hittime[i] = hittime->values[n];
        }
    }
    return part;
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
    const Part& first = parts.front();
    const CacheOptions options = parseCacheOptionsText(first.cache, merged.partFiles.front().string());

    // Each kind's particles of every part, in id order: the points of the whole run's frame.
    std::vector<ParticleSet> sets;
    FrameGroups groups;
    std::vector<std::string> substeps;
    for (const Part& p : parts) substeps.push_back(p.substeps);
    const std::string steps = mostSubsteps(substeps);  // names every kind of the run
    for (ParticleKind k : kKinds) {
        std::vector<const ParticleSet*> of;
        for (const Part& p : parts)
            if (auto it = p.sets.find(k); it != p.sets.end()) of.push_back(&it->second);
        const bool named = steps.find(std::string(particleKindName(k)) + ":") != std::string::npos;
        if (of.empty() && !named) continue;
        // A part with no points has no attributes to say whether the run kept hits; the others do.
        const bool hits = std::any_of(of.begin(), of.end(), [](const ParticleSet* s) { return s->tracksHits(); });
        ParticleSet all(false, k == ParticleKind::Leaves, hits);
        for (const ParticleSet* s : of) {
            if (s->tracksHits() != hits)
                throw InputError(whole +
                                 ": some of its parts have hit attributes and some do not (parts of two runs?)");
            all.append(*s);
        }
        std::vector<std::size_t> order(all.size());
        std::iota(order.begin(), order.end(), std::size_t(0));
        // Ids are unique, so the order is the same whatever the threads.
        parallelSort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all.id[a] < all.id[b]; });
        ParticleSet sorted(false, k == ParticleKind::Leaves, hits);
        sorted.resize(all.size());
        ParticleSet::forEachColumnMember(false, k == ParticleKind::Leaves, hits, [&](auto member) {
            for (std::size_t i = 0; i < order.size(); ++i) (sorted.*member)[i] = (all.*member)[order[i]];
        });
        for (std::size_t i = 1; i < sorted.size(); ++i) {
            if (sorted.id[i] == sorted.id[i - 1])
                throw InputError(whole + ": particle id " + std::to_string(sorted.id[i]) + " is in two parts");
        }
        merged.points += sorted.size();
        sets.push_back(std::move(sorted));
        groups.setNames.emplace_back(particleKindName(k));
    }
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
