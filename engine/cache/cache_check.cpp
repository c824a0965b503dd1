#include "engine/cache/cache_check.h"

#include <signal.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "core/errors.h"
#include "core/vdb_file_check.h"
#include "engine/cache/cache_sequence.h"
#include "engine/cache/vdb_file.h"

namespace windfx {

namespace fs = std::filesystem;
namespace vdbp = openvdb::points;

namespace {

constexpr std::array<const char*, 7> kPointMetadata = {"frame",  "time",    "fps",           "seed",
                                                       "preset", "up_axis", "windfx_version"};
constexpr std::array<const char*, 3> kVolumeMetadata = {"frame", "time", "fps"};
constexpr std::array<const char*, 5> kAgreeingMetadata = {"fps", "seed", "preset", "up_axis", "windfx_version"};
constexpr std::array<const char*, 7> kRequiredAttributes = {"P", "v", "id", "age", "life", "pscale", "Cd"};
// Optional ([cache] hit_attributes), but all four or none.
constexpr std::array<const char*, 4> kHitAttributes = {"hitpos", "hitnml", "hitv", "hittime"};
constexpr std::uint64_t kBirthIndexMask = (std::uint64_t(1) << 40) - 1;  // particleId's low bits

std::string number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string plural(std::uint64_t n, const std::string& word)
{
    return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// How often something happened in a frame, and the first time: one problem line per check and
// frame, not one per particle.
struct Tally {
    std::uint64_t count = 0;
    std::string first;
    template <class Describe>
    void add(Describe&& describe)
    {
        if (count++ == 0) first = describe();
    }
    /// "3 nouns rest (first: …)".
    std::string message(const std::string& noun, const std::string& rest = "") const
    {
        return plural(count, noun) + rest + " (first: " + first + ")";
    }
};

// ---- Values -------------------------------------------------------------------------------

template <std::floating_point T>
bool finite(T v)
{
    return std::isfinite(v);
}
template <class T>
bool finite(const openvdb::math::Vec2<T>& v)
{
    return finite(v[0]) && finite(v[1]);
}
template <class T>
bool finite(const openvdb::math::Vec3<T>& v)
{
    return finite(v[0]) && finite(v[1]) && finite(v[2]);
}
template <class T>
bool finite(const openvdb::math::Quat<T>& q)
{
    return finite(q.x()) && finite(q.y()) && finite(q.z()) && finite(q.w());
}

// Calls f(T{}) with the floating-point value type an attribute's type name stands for; false for
// the others (integers, strings, groups), which cannot hold a NaN.
template <class F>
bool visitFloatingType(const std::string& type, F&& f)
{
    namespace m = openvdb::math;
    if (type == "float") return f(float{}), true;
    if (type == "double") return f(double{}), true;
    if (type == "vec2s") return f(m::Vec2<float>{}), true;
    if (type == "vec2d") return f(m::Vec2<double>{}), true;
    if (type == "vec3s") return f(m::Vec3<float>{}), true;
    if (type == "vec3d") return f(m::Vec3<double>{}), true;
    if (type == "quats") return f(m::Quat<float>{}), true;
    if (type == "quatd") return f(m::Quat<double>{}), true;
    return false;
}

using PointLeaf = vdbp::PointDataTree::LeafNodeType;

// A scalar attribute of one leaf as doubles, whatever its float type and codec.
bool readScalars(const PointLeaf& leaf, std::size_t pos, const std::string& type, std::vector<double>& out)
{
    auto read = [&](auto tag) {
        const vdbp::AttributeHandle<decltype(tag)> h(leaf.constAttributeArray(pos));
        out.resize(h.size());
        for (openvdb::Index i = 0; i < h.size(); ++i) out[i] = static_cast<double>(h.get(i));
    };
    if (type == "float") return read(float{}), true;
    if (type == "double") return read(double{}), true;
    return false;
}

bool readIds(const PointLeaf& leaf, std::size_t pos, const std::string& type, std::vector<std::int64_t>& out)
{
    auto read = [&](auto tag) {
        const vdbp::AttributeHandle<decltype(tag)> h(leaf.constAttributeArray(pos));
        out.resize(h.size());
        for (openvdb::Index i = 0; i < h.size(); ++i) out[i] = static_cast<std::int64_t>(h.get(i));
    };
    if (type == "int64") return read(std::int64_t{}), true;
    if (type == "int32") return read(std::int32_t{}), true;
    return false;
}

std::optional<double> numberMetadata(const openvdb::MetaMap& meta, const std::string& key)
{
    if (auto m = meta.getMetadata<openvdb::DoubleMetadata>(key)) return m->value();
    if (auto m = meta.getMetadata<openvdb::FloatMetadata>(key)) return m->value();
    if (auto m = meta.getMetadata<openvdb::Int64Metadata>(key)) return static_cast<double>(m->value());
    if (auto m = meta.getMetadata<openvdb::Int32Metadata>(key)) return m->value();
    return std::nullopt;
}

bool processRunning(std::int64_t pid)
{
    if (pid <= 0 || pid > 0x7fffffff) return false;
    // Signal 0 only asks whether the process exists; EPERM means it does, owned by someone else.
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// ---- One frame's points ---------------------------------------------------------------------

struct TrackedPoint {
    std::int64_t id;
    double age;  // s, NaN when the frame has no age
};

struct PointFrame {
    std::uint64_t count = 0;
    bool hasIds = false, hasAges = false;
    double ageRounding = kAgeRoundingFloat;
    std::vector<TrackedPoint> points;  // sorted by id, each id once
};

using Report = std::function<void(const std::string& check, const std::string& message)>;

// The span of time whose hits a frame holds, (time − 1/fps, time], widened by float rounding.
struct FrameSpan {
    double from, to;  // s
};

PointFrame scanPoints(const vdbp::PointDataGrid& grid, std::optional<FrameSpan> span, const Report& report)
{
    PointFrame frame;
    std::map<std::string, Tally> nonFinite;
    Tally ageRange, hitTime;
    std::vector<double> hitTimes;
    std::vector<std::int64_t> ids;
    std::vector<double> ages, lives;
    bool first = true;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        const vdbp::AttributeSet::Descriptor& d = leaf->attributeSet().descriptor();
        const std::size_t idPos = d.find("id"), agePos = d.find("age"), lifePos = d.find("life");
        const auto typeOf = [&](std::size_t pos) { return d.type(pos).first; };
        const bool hasIds = idPos != vdbp::AttributeSet::INVALID_POS && readIds(*leaf, idPos, typeOf(idPos), ids);
        const bool hasAges =
            agePos != vdbp::AttributeSet::INVALID_POS && readScalars(*leaf, agePos, typeOf(agePos), ages);
        const bool hasLives =
            lifePos != vdbp::AttributeSet::INVALID_POS && readScalars(*leaf, lifePos, typeOf(lifePos), lives);
        if (first) {
            // Every leaf of a point grid shares one descriptor: the first one speaks for all.
            std::string missing;
            for (const char* name : kRequiredAttributes)
                if (d.find(name) == vdbp::AttributeSet::INVALID_POS)
                    missing += std::string(missing.empty() ? "" : ", ") + name;
            if (!missing.empty()) report("attributes", "missing attributes: " + missing);
            std::string hits, noHits;
            for (const char* name : kHitAttributes)
                (d.find(name) == vdbp::AttributeSet::INVALID_POS ? noHits : hits) += std::string(" ") + name;
            if (!hits.empty() && !noHits.empty()) report("attributes", "hit attributes" + hits + " without" + noHits);
            if (idPos != vdbp::AttributeSet::INVALID_POS && !hasIds)
                report("attributes", "id is " + typeOf(idPos) + ", not an integer");
            frame.hasIds = hasIds, frame.hasAges = hasAges;
            if (hasAges && d.type(agePos).second != "null") frame.ageRounding = kAgeRoundingHalf;
            first = false;
        }
        const std::size_t n = leaf->pointCount();
        auto idAt = [&](std::size_t i) {
            return hasIds ? "id " + std::to_string(ids[i]) : "point " + std::to_string(i);
        };
        for (const auto& [name, pos] : d.map()) {
            visitFloatingType(typeOf(pos), [&, name = name, pos = pos](auto tag) {
                const vdbp::AttributeHandle<decltype(tag)> h(leaf->constAttributeArray(pos));
                const openvdb::Index stride = h.hasConstantStride() ? h.stride() : 1;
                for (openvdb::Index i = 0; i < h.size(); ++i)
                    for (openvdb::Index m = 0; m < stride; ++m)
                        if (!finite(h.get(i, m))) nonFinite[name].add([&] { return idAt(i); });
            });
        }
        if (const std::size_t hitPos = d.find("hittime");
            span && hitPos != vdbp::AttributeSet::INVALID_POS && readScalars(*leaf, hitPos, typeOf(hitPos), hitTimes)) {
            for (std::size_t i = 0; i < n; ++i) {
                const double t = hitTimes[i];
                if (t != -1.0 && !(t >= span->from && t <= span->to))
                    hitTime.add([&] { return idAt(i) + ", hittime " + number(t) + " s"; });
            }
        }
        if (hasAges && hasLives) {
            for (std::size_t i = 0; i < n; ++i) {
                if (ages[i] < 0.0 || ages[i] > lives[i])
                    ageRange.add(
                        [&] { return idAt(i) + ", age " + number(ages[i]) + " s, life " + number(lives[i]) + " s"; });
            }
        }
        if (hasIds) {
            for (std::size_t i = 0; i < n; ++i) frame.points.push_back({ids[i], hasAges ? ages[i] : std::nan("")});
        }
        frame.count += n;
    }
    for (const auto& [name, tally] : nonFinite) report("non_finite", tally.message("non-finite value", " in " + name));
    if (ageRange.count) report("age_range", ageRange.message("point", " with age outside [0, life]"));
    if (hitTime.count)
        report("hit_time", hitTime.message("point", " with hittime neither -1 nor in the frame's span [" +
                                                        number(span->from) + ", " + number(span->to) + "] s"));

    std::sort(frame.points.begin(), frame.points.end(),
              [](const TrackedPoint& a, const TrackedPoint& b) { return a.id < b.id; });
    Tally duplicates;
    for (std::size_t i = 1; i < frame.points.size(); ++i) {
        if (frame.points[i].id == frame.points[i - 1].id)
            duplicates.add([&] { return "id " + std::to_string(frame.points[i].id); });
    }
    if (duplicates.count) {
        report("duplicate_id", duplicates.message("duplicate id"));
        frame.points.erase(std::unique(frame.points.begin(), frame.points.end(),
                                       [](const TrackedPoint& a, const TrackedPoint& b) { return a.id == b.id; }),
                           frame.points.end());
    }
    if (auto count = grid.getMetadata<openvdb::Int64Metadata>("point_count");
        count && count->value() >= 0 && std::uint64_t(count->value()) != frame.count) {
        report("attributes", "point_count metadata " + std::to_string(count->value()) + " but the grid holds " +
                                 std::to_string(frame.count) + " points");
    }
    return frame;
}

// ---- Other grids --------------------------------------------------------------------------

template <class GridT>
void scanValues(const GridT& grid, bool fog, const Report& report)
{
    using Value = typename GridT::ValueType;
    Tally nonFinite, negative;
    auto check = [&](const Value& v, const openvdb::Coord& at, const char* where) {
        auto place = [&] {
            return std::string(where) + " [" + std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " +
                   std::to_string(at.z()) + "]";
        };
        if (!finite(v)) {
            nonFinite.add(place);
        } else if constexpr (std::is_floating_point_v<Value>) {
            if (fog && v < 0) negative.add([&] { return number(v) + " at " + place(); });
        }
    };
    check(grid.background(), openvdb::Coord(), "background");
    for (auto it = grid.tree().cbeginValueAll(); it; ++it)
        check(*it, it.getCoord(), it.isVoxelValue() ? "voxel" : "tile");
    const std::string name = "grid " + grid.getName() + ": ";
    if (nonFinite.count) report("non_finite", name + nonFinite.message("non-finite value"));
    if (negative.count) report("negative_density", name + negative.message("negative value"));
}

void scanGrid(const openvdb::GridBase& base, const Report& report)
{
    const bool fog = base.getName() == "density" || base.getGridClass() == openvdb::GRID_FOG_VOLUME;
    // By type name, as openvdb::gridPtrCast does: safe across shared-library boundaries.
    if (base.isType<openvdb::FloatGrid>()) return scanValues(static_cast<const openvdb::FloatGrid&>(base), fog, report);
    if (base.isType<openvdb::DoubleGrid>())
        return scanValues(static_cast<const openvdb::DoubleGrid&>(base), fog, report);
    if (base.isType<openvdb::Vec3SGrid>())
        return scanValues(static_cast<const openvdb::Vec3SGrid&>(base), false, report);
    if (base.isType<openvdb::Vec3DGrid>())
        return scanValues(static_cast<const openvdb::Vec3DGrid&>(base), false, report);
    // Other value types (bool, integer, point index) hold no floating-point values.
}

// ---- One sequence ---------------------------------------------------------------------------

class SequenceChecker {
public:
    explicit SequenceChecker(const CacheSequence& sequence) : mSequence(sequence)
    {
        mSummary.pattern = sequence.pattern().string();
        mSummary.files = sequence.frames.size();
        if (!sequence.frames.empty())
            mSummary.first = sequence.frames.front().frame, mSummary.last = sequence.frames.back().frame;
    }

    void check(const SequenceFrame& frame);
    /// The sequence's problems, sorted by frame, and its summary.
    std::vector<CacheIssue> finish(SequenceSummary& summary);

private:
    void problem(const std::string& file, std::optional<std::int64_t> frame, const std::string& check,
                 const std::string& message)
    {
        mProblems.push_back({file, frame, check, message});
    }
    void checkMetadata(const SequenceFrame& frame, const openvdb::MetaMap& meta, bool pointFrame, const Report& report);
    void checkContinuity(const SequenceFrame& frame, PointFrame& points, const Report& report);

    const CacheSequence& mSequence;
    SequenceSummary mSummary;
    std::vector<CacheIssue> mProblems;
    std::optional<std::int64_t> mLastFrame;  // the previous file's frame number, read or not
    std::string mLastName;

    openvdb::MetaMap::Ptr mReference;  // the first readable frame's metadata
    std::string mReferenceName;
    std::optional<double> mFps;  // the reference's fps when positive: ages grow by gap / fps

    std::vector<TrackedPoint> mPrevious;  // the last frame read that had ids, sorted by id
    std::optional<std::int64_t> mPreviousFrame;
    std::unordered_map<std::uint64_t, std::uint64_t> mHighWater;  // emitter → largest birth index seen

    std::set<std::string> mGridNames;
    std::vector<std::pair<std::string, std::optional<std::int64_t>>> mWithoutPoints;  // decided at finish
};

void SequenceChecker::check(const SequenceFrame& frame)
{
    const std::string file = frame.path.string();
    if (frame.frame && mLastFrame) {
        if (*frame.frame == *mLastFrame) {
            problem(file, frame.frame, "duplicate_frame",
                    "frame " + std::to_string(*frame.frame) + " is also in " + mLastName);
            return;
        }
        if (*frame.frame > *mLastFrame + 1) {
            const std::int64_t from = *mLastFrame + 1, to = *frame.frame - 1;
            problem(mSequence.framePath(from).string(), from, "missing_frame",
                    from == to ? "missing frame"
                               : "missing frames " + std::to_string(from) + "-" + std::to_string(to) + " (" +
                                     std::to_string(to - from + 1) + " frames)");
        }
    }
    mLastFrame = frame.frame, mLastName = frame.path.filename().string();
    const Report report = [&](const std::string& check, const std::string& message) {
        problem(file, frame.frame, check, message);
    };

    openvdb::MetaMap::Ptr meta;
    openvdb::GridPtrVecPtr grids;
    if (const auto why = vdbFileProblem(file)) return report("unreadable", "not a readable VDB file: " + *why);
    try {
        openvdb::io::File in(file);
        in.open(/*delayLoad=*/false);  // read everything now: a damaged file fails here
        meta = in.getMetadata();
        grids = in.getGrids();
        in.close();
    } catch (const std::exception& e) {
        std::string what = e.what();
        std::replace(what.begin(), what.end(), '\n', ' ');
        return report("unreadable", "not a readable VDB file: " + what);
    }
    if (!grids || grids->empty()) return report("no_grids", "the file holds no grid");

    vdbp::PointDataGrid::ConstPtr points;
    bool named = false;  // a grid "points" of another type is reported here, not again at finish
    for (const openvdb::GridBase::Ptr& g : *grids) {
        if (g->getName() == "points") {
            named = true;
            points = openvdb::gridConstPtrCast<vdbp::PointDataGrid>(g);
            if (!points)
                report("no_points", "the grid \"points\" is a " + g->valueType() + " grid, not a PointDataGrid");
        } else {
            mGridNames.insert(g->getName());
            scanGrid(*g, report);
        }
    }
    checkMetadata(frame, *meta, points != nullptr, report);
    if (!points) {
        if (!named) mWithoutPoints.emplace_back(file, frame.frame);
        return;
    }
    std::optional<FrameSpan> span;
    const std::optional<double> time = numberMetadata(*meta, "time"), fps = numberMetadata(*meta, "fps");
    if (time && fps && std::isfinite(*time) && std::isfinite(*fps) && *fps > 0) {
        // hittime is a float: its rounding at the frame's time, and the step's end at most.
        const double rounding = 1e-6 * std::max(1.0, std::abs(*time));
        span = FrameSpan{*time - 1.0 / *fps - rounding, *time + rounding};
    }
    PointFrame scanned = scanPoints(*points, span, report);
    mSummary.minPoints = mSummary.points ? std::min(mSummary.minPoints, scanned.count) : scanned.count;
    mSummary.maxPoints = mSummary.points ? std::max(mSummary.maxPoints, scanned.count) : scanned.count;
    mSummary.points = true;
    checkContinuity(frame, scanned, report);
}

void SequenceChecker::checkMetadata(const SequenceFrame& frame, const openvdb::MetaMap& meta, bool pointFrame,
                                    const Report& report)
{
    std::string missing;
    std::set<std::string> missingKeys;
    auto require = [&](const auto& keys) {
        for (const char* key : keys)
            if (!meta[key]) missing += std::string(missing.empty() ? "" : ", ") + key, missingKeys.insert(key);
    };
    pointFrame ? require(kPointMetadata) : require(kVolumeMetadata);
    if (!missing.empty()) report("metadata", "missing metadata: " + missing);

    const std::optional<double> frameMeta = numberMetadata(meta, "frame"), time = numberMetadata(meta, "time"),
                                fps = numberMetadata(meta, "fps");
    if (frameMeta && frame.frame && *frameMeta != static_cast<double>(*frame.frame))
        report("metadata",
               "frame metadata " + number(*frameMeta) + " but the file name says " + std::to_string(*frame.frame));
    if (fps && !(std::isfinite(*fps) && *fps > 0))
        report("metadata", "fps " + number(*fps) + " is not a positive number");
    const std::optional<double> frameNumber = frameMeta     ? frameMeta
                                              : frame.frame ? std::optional<double>(static_cast<double>(*frame.frame))
                                                            : std::nullopt;
    if (time && fps && frameNumber && std::isfinite(*fps) && *fps > 0) {
        const double expected = *frameNumber / *fps;
        if (!(std::abs(*time - expected) <= kTimeTolerance * std::max(1.0, std::abs(expected))))
            report("metadata", "time " + number(*time) + " s is not frame / fps = " + number(expected) + " s");
    }

    if (!mReference) {
        mReference = std::make_shared<openvdb::MetaMap>(meta);
        mReferenceName = frame.path.filename().string();
        if (fps && std::isfinite(*fps) && *fps > 0) mFps = *fps;
        return;
    }
    std::string absent;  // keys the reference has and this frame lacks, beyond those required above
    for (const char* key : kAgreeingMetadata) {
        const openvdb::Metadata::ConstPtr ours = meta[key], theirs = (*mReference)[key];
        if (ours && theirs && !(*ours == *theirs)) {
            report("metadata",
                   std::string(key) + " " + ours->str() + " differs from " + theirs->str() + " in " + mReferenceName);
        } else if (ours && !theirs) {
            report("metadata", std::string(key) + " " + ours->str() + " but " + mReferenceName + " has none");
        } else if (!ours && theirs && !missingKeys.count(key)) {
            absent += std::string(absent.empty() ? "" : ", ") + key;
        }
    }
    if (!absent.empty()) report("metadata", "no " + absent + " metadata, which " + mReferenceName + " has");
}

void SequenceChecker::checkContinuity(const SequenceFrame& frame, PointFrame& current, const Report& report)
{
    if (!current.hasIds) {
        mPrevious.clear(), mPreviousFrame.reset();
        return;
    }
    const bool compare = frame.frame && mPreviousFrame && mFps;
    if (compare) {
        const double expected = static_cast<double>(*frame.frame - *mPreviousFrame) / *mFps;  // s since then
        const double slack = kAgeStepTolerance / *mFps;
        Tally ageStep, reappearing, newborn;
        std::size_t p = 0;
        for (const TrackedPoint& c : current.points) {
            while (p < mPrevious.size() && mPrevious[p].id < c.id) ++p;
            if (p < mPrevious.size() && mPrevious[p].id == c.id) {
                const double step = c.age - mPrevious[p].age;
                const double tolerance = slack + current.ageRounding * (std::abs(c.age) + std::abs(mPrevious[p].age));
                if (std::abs(step - expected) > tolerance) {
                    ageStep.add([&] {
                        return "id " + std::to_string(c.id) + ", age " + number(mPrevious[p].age) + " s in frame " +
                               std::to_string(*mPreviousFrame) + ", " + number(c.age) + " s now";
                    });
                }
                continue;
            }
            const auto bits = static_cast<std::uint64_t>(c.id);
            const auto mark = mHighWater.find(bits >> 40);
            if (mark != mHighWater.end() && (bits & kBirthIndexMask) <= mark->second) {
                reappearing.add([&] {
                    return "id " + std::to_string(c.id) + ": emitter " + std::to_string(bits >> 40) + ", birth " +
                           std::to_string(bits & kBirthIndexMask) + ", absent from frame " +
                           std::to_string(*mPreviousFrame);
                });
            } else if (c.age > expected + slack + current.ageRounding * std::abs(c.age)) {
                newborn.add([&] { return "id " + std::to_string(c.id) + ", age " + number(c.age) + " s"; });
            }
        }
        if (reappearing.count) report("reappearing_id", reappearing.message("reappearing id"));
        if (ageStep.count) {
            report("age_step", ageStep.message("survivor", " whose age did not grow by " + number(expected) +
                                                               " s since frame " + std::to_string(*mPreviousFrame)));
        }
        if (newborn.count) {
            report("newborn_age", newborn.message("new id", " older than the " + number(expected) + " s since frame " +
                                                                std::to_string(*mPreviousFrame)));
        }
    }
    for (const TrackedPoint& c : current.points) {
        const auto bits = static_cast<std::uint64_t>(c.id);
        auto [it, inserted] = mHighWater.try_emplace(bits >> 40, bits & kBirthIndexMask);
        if (!inserted) it->second = std::max(it->second, bits & kBirthIndexMask);
    }
    mPrevious = std::move(current.points);
    mPreviousFrame = frame.frame;
}

std::vector<CacheIssue> SequenceChecker::finish(SequenceSummary& summary)
{
    // A sequence none of whose frames has points holds volumes (a wind, a density): only a
    // point sequence must have `points` in every frame.
    if (mSummary.points) {
        for (const auto& [file, frame] : mWithoutPoints)
            problem(file, frame, "no_points", "no PointDataGrid \"points\"");
    }
    mSummary.grids.assign(mGridNames.begin(), mGridNames.end());
    summary = mSummary;
    std::stable_sort(mProblems.begin(), mProblems.end(), [](const CacheIssue& a, const CacheIssue& b) {
        return a.frame.value_or(std::numeric_limits<std::int64_t>::min()) <
               b.frame.value_or(std::numeric_limits<std::int64_t>::min());
    });
    return std::move(mProblems);
}

bool endsWithVdb(const fs::path& path)
{
    const std::string name = path.filename().string();
    return name.size() > 4 && name.compare(name.size() - 4, 4, ".vdb") == 0;
}

CacheIssue temporaryWarning(const StaleTemporary& t)
{
    const fs::path final = t.path.parent_path() / t.finalName;
    std::error_code ec;
    std::string message =
        "stale temporary of an interrupted write of " + t.finalName + " (pid " + std::to_string(t.pid) +
        (processRunning(t.pid) ? " is still running: a write may be in progress)" : " is no longer running)");
    if (!fs::exists(final, ec)) message += "; " + t.finalName + " itself is absent";
    return {t.path.string(), t.frame, "stale_temporary", message};
}

}  // namespace

std::string CacheIssue::describe() const { return file + (frame ? ":" + std::to_string(*frame) : "") + ": " + message; }

std::string CacheCheckReport::summary() const
{
    std::string s = plural(frames, "frame") + " in " + plural(sequences.size(), "sequence") + ", " +
                    plural(problems.size(), "problem");
    if (!warnings.empty()) s += ", " + plural(warnings.size(), "warning");
    return s;
}

CacheCheckReport checkCache(const fs::path& path)
{
    initializeOpenVdb();
    std::error_code ec;
    CacheFolder folder;
    if (fs::is_directory(path, ec)) {
        folder = scanCacheFolder(path);
        if (folder.sequences.empty()) {
            throw InputError(path.string() + ": no .vdb files in the folder" +
                             (folder.temporaries.empty()
                                  ? ""
                                  : " (only " + plural(folder.temporaries.size(), "stale temporary file") + ")"));
        }
    } else if (fs::is_regular_file(path, ec) && endsWithVdb(path)) {
        folder.sequences.push_back(sequenceOfFile(path));
        // The file's own leftovers: a temporary of it means a later write of this frame was killed.
        const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
        for (const StaleTemporary& t : scanCacheFolder(parent).temporaries) {
            if (t.finalName == path.filename().string())
                folder.temporaries.push_back({path.parent_path() / t.path.filename(), t.finalName, t.pid, t.frame});
        }
    } else if (fs::exists(path, ec)) {
        throw InputError(path.string() + ": not a folder or a .vdb file");
    } else {
        throw InputError(path.string() + ": no such file or folder");
    }

    CacheCheckReport report;
    report.path = path.string();
    for (const CacheSequence& sequence : folder.sequences) {
        SequenceChecker checker(sequence);
        for (const SequenceFrame& frame : sequence.frames) checker.check(frame);
        report.frames += sequence.frames.size();
        std::vector<CacheIssue> problems = checker.finish(report.sequences.emplace_back());
        report.problems.insert(report.problems.end(), problems.begin(), problems.end());
    }
    for (const StaleTemporary& t : folder.temporaries) report.warnings.push_back(temporaryWarning(t));
    return report;
}

}  // namespace windfx
