#pragma once
// What a frame's point grid holds, said once for both ways of building it (point_grids.h): the
// frame's numbering of its sets' points, the written positions, and every other attribute with
// its codec and the value each point gets. Internal to the engine (it exposes OpenVDB types).
#include <openvdb/openvdb.h>
#include <openvdb/points/AttributeArray.h>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/cache/cache_options.h"
#include "engine/cache/frame_contract.h"
#include "engine/cache/up_axis.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx {

// The frame's numbering of the sets' points, taken once: a set's size() is its id column's,
// which a caller may free while the frame is written (FrameColumns).
struct FramePart {
    const ParticleSet* set;
    std::size_t end;  // one past the set's last point in the frame's numbering
};

// The sets one after the other, and which holds a point found in constant time, however many
// sets there are (a --low-memory frame is written from every cohort's own sets).
class FrameNumbering {
public:
    FrameNumbering() = default;
    explicit FrameNumbering(std::vector<FramePart> parts) : mParts(std::move(parts))
    {
        const std::size_t n = mParts.empty() ? 0 : mParts.back().end;
        mFirstPart.resize(n / kBlock + 1);
        std::size_t k = 0;
        for (std::size_t b = 0; b < mFirstPart.size(); ++b) {
            while (k + 1 < mParts.size() && b * kBlock >= mParts[k].end) ++k;
            mFirstPart[b] = static_cast<std::uint32_t>(k);
        }
    }
    std::size_t size() const { return mParts.size(); }
    bool empty() const { return mParts.empty(); }
    const FramePart& operator[](std::size_t k) const { return mParts[k]; }
    const FramePart& back() const { return mParts.back(); }
    auto begin() const { return mParts.begin(); }
    auto end() const { return mParts.end(); }
    std::size_t begin(std::size_t k) const { return k == 0 ? 0 : mParts[k - 1].end; }

    /// The part holding the frame's point n.
    std::size_t partOf(std::size_t n) const
    {
        std::size_t k = mFirstPart[n / kBlock];
        while (k + 1 < mParts.size() && n >= mParts[k].end) ++k;
        return k;
    }

private:
    static constexpr std::size_t kBlock = 1024;
    std::vector<FramePart> mParts;
    std::vector<std::uint32_t> mFirstPart;  // the part holding point b·kBlock, for every block b
};

inline FrameNumbering numberingOf(const std::vector<const ParticleSet*>& sets)
{
    std::vector<FramePart> parts;
    std::size_t end = 0;
    for (const ParticleSet* s : sets) parts.push_back({s, end += s->size()});
    return FrameNumbering(std::move(parts));
}

inline std::size_t pointCount(const FrameNumbering& parts) { return parts.empty() ? 0 : parts.back().end; }

// The points a block read (Read::block, SetsAttribute::gatherBlocks) finds at once, unless the
// Read names its own (Read::kBlock).
constexpr std::size_t kReadBlock = 64;
template <class Read>
constexpr std::size_t readBlockOf()
{
    if constexpr (requires { Read::kBlock; })
        return Read::kBlock;
    else
        return kReadBlock;
}

// Asks for the cache line of a column's element i ahead of reading it: a gather in the grid's
// order jumps through the columns, and without this each value waits for memory in turn. An
// asm statement on x86, as g++ 12 drops a __builtin_prefetch whose function it inlines late
// (it takes such a function for one without effects).
template <class T>
void touch(const Column<T>& column, std::size_t i)
{
    if (i >= column.size()) return;
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetcht0 %0" : : "m"(column.data()[i]));
#else
    __builtin_prefetch(column.data() + i);
#endif
}
struct TouchingNothing {
    void operator()(const ParticleSet&, std::size_t) const {}
};

// Every set's points under one index, in set order, as OpenVDB's converters read them
// (value_type, size(), get(value, n, m) and, for positions, PosType and getPos): each value is
// read from the sets' columns where it is asked for, so writing gathers no copy of a column.
// prefetch(n) asks for what reading n will read (Touch(set, i): see touch).
template <class Value, class Read, class Touch = TouchingNothing>
class SetsAttribute {
public:
    using value_type = Value;
    using PosType = Value;

    SetsAttribute(const FrameNumbering& parts, Read read, Touch touch = {})
        : mParts(parts), mRead(std::move(read)), mTouch(std::move(touch))
    {
    }
    std::size_t size() const { return pointCount(mParts); }
    Value operator[](std::size_t n) const
    {
        const std::size_t k = mParts.partOf(n);
        return read(k, n - mParts.begin(k));
    }
    void prefetch(std::size_t n) const
    {
        const std::size_t k = mParts.partOf(n);
        mTouch(*mParts[k].set, n - mParts.begin(k));
    }
    /// Calls f(j, value of point order[j]) for every j of [0, n) in turn, asking for each value
    /// `ahead` points before it is read: a gather in the grid's order, with the set found once
    /// when the frame holds one.
    template <class F>
    void gather(const std::uint32_t* order, std::size_t n, F&& f, std::size_t ahead = 16) const
    {
        if constexpr (requires(const Read& r, const ParticleSet* const* s, const std::uint32_t* i, Value* out) {
                          r.block(s, i, std::size_t{}, out);
                      }) {
            gatherBlocks(order, n, f);
            return;
        }
        if (mParts.size() == 1) {
            const ParticleSet& s = *mParts[0].set;
            for (std::size_t j = 0; j < n; ++j) {
                if (j + ahead < n) mTouch(s, order[j + ahead]);
                f(j, read(0, order[j]));
            }
            return;
        }
        // Each point's set found once, `ahead` points before it is read (a ring of where they are).
        constexpr std::size_t kRing = 64;
        ahead = std::min(ahead, kRing - 1);
        std::uint32_t part[kRing], index[kRing];
        auto find = [&](std::size_t j) {
            const std::size_t k = mParts.partOf(order[j]);
            part[j % kRing] = static_cast<std::uint32_t>(k);
            index[j % kRing] = static_cast<std::uint32_t>(order[j] - mParts.begin(k));
            mTouch(*mParts[k].set, index[j % kRing]);
        };
        for (std::size_t j = 0; j < std::min(ahead, n); ++j) find(j);
        for (std::size_t j = 0; j < n; ++j) {
            if (j + ahead < n) find(j + ahead);
            f(j, read(part[j % kRing], index[j % kRing]));
        }
    }
    void get(Value& value, std::size_t n, openvdb::Index = 0) const { value = (*this)[n]; }
    void getPos(std::size_t n, Value& xyz) const { get(xyz, n); }

private:
    // For a Read that finds a block of values at once (Read::block(sets, indices, m, out), sets[t]
    // holding point indices[t]): the block's points found, then read together.
    template <class F>
    void gatherBlocks(const std::uint32_t* order, std::size_t n, F& f) const
    {
        constexpr std::size_t kBlock = readBlockOf<Read>();
        const ParticleSet* sets[kBlock];
        std::uint32_t index[kBlock];
        Value values[kBlock];
        for (std::size_t first = 0; first < n; first += kBlock) {
            const std::size_t m = std::min(kBlock, n - first);
            for (std::size_t t = 0; t < m; ++t) {
                const std::size_t k = partOf(order[first + t]);
                sets[t] = mParts[k].set;
                index[t] = static_cast<std::uint32_t>(order[first + t] - mParts.begin(k));
                // What the next block reads, asked for a block ahead.
                if (first + kBlock + t < n) {
                    const std::size_t next = order[first + kBlock + t], l = partOf(next);
                    mTouch(*mParts[l].set, next - mParts.begin(l));
                }
            }
            mRead.block(sets, index, m, values);
            for (std::size_t t = 0; t < m; ++t) f(first + t, values[t]);
        }
    }

    std::size_t partOf(std::size_t n) const { return mParts.size() == 1 ? 0 : mParts.partOf(n); }

    // Point i of part k: Read(set, i), or Read(set, i, k) for a value that depends on the part.
    Value read(std::size_t k, std::size_t i) const
    {
        if constexpr (std::is_invocable_v<const Read&, const ParticleSet&, std::size_t, std::size_t>)
            return mRead(*mParts[k].set, i, k);
        else
            return mRead(*mParts[k].set, i);
    }

    const FrameNumbering& mParts;
    Read mRead;
    Touch mTouch;
};

template <class Value, class Read, class Touch = TouchingNothing>
SetsAttribute<Value, Read, Touch> setsAttribute(const FrameNumbering& parts, Read read, Touch touch = {})
{
    return SetsAttribute<Value, Read, Touch>(parts, std::move(read), std::move(touch));
}

inline openvdb::Vec3f vdbVec(const Vec3f& v) { return openvdb::Vec3f(v.x, v.y, v.z); }

// pscale and Cd, from a set's columns or found from its ids a block at a time
// (ParticleAppearance::pscales, colours: the hashes in SIMD, the ids read together). `Colour`
// turns the colour into the written value.
// The ids of a block's points whose sets find their appearance (all from one simulation: one
// ParticleAppearance), the others' values read from their columns by `kept`.
template <class Value, class Kept, class Found>
void readAppearanceBlock(const ParticleSet* const* sets, const std::uint32_t* index, std::size_t m, Value* out,
                         Kept kept, Found found)
{
    std::int64_t ids[kReadBlock];
    std::uint32_t at[kReadBlock];
    std::size_t derived = 0;
    const ParticleAppearance* appearance = nullptr;
    for (std::size_t t = 0; t < m; ++t) {
        const ParticleSet& s = *sets[t];
        if (s.keepsAppearance() || (appearance && s.appearance().get() != appearance)) {
            out[t] = kept(s, index[t]);
            continue;
        }
        appearance = s.appearance().get();
        ids[derived] = s.id[index[t]], at[derived++] = static_cast<std::uint32_t>(t);
    }
    if (derived == 0) return;
    Value values[kReadBlock];
    found(*appearance, ids, derived, values);
    for (std::size_t d = 0; d < derived; ++d) out[at[d]] = values[d];
}

struct PscaleRead {
    float operator()(const ParticleSet& s, std::size_t i) const { return s.pscaleAt(i); }
    void block(const ParticleSet* const* sets, const std::uint32_t* index, std::size_t m, float* out) const
    {
        readAppearanceBlock(
            sets, index, m, out, [](const ParticleSet& s, std::size_t i) { return s.pscaleAt(i); },
            [](const ParticleAppearance& a, const std::int64_t* ids, std::size_t n, float* values) {
                a.pscales(ids, n, values);
            });
    }
};
template <class Colour>
struct ColourRead {
    Colour colour;
    openvdb::Vec3f operator()(const ParticleSet& s, std::size_t i) const { return colour(s.colourAt(i)); }
    void block(const ParticleSet* const* sets, const std::uint32_t* index, std::size_t m, openvdb::Vec3f* out) const
    {
        Vec3f c[kReadBlock];
        readAppearanceBlock(
            sets, index, m, c, [](const ParticleSet& s, std::size_t i) { return s.colourAt(i); },
            [](const ParticleAppearance& a, const std::int64_t* ids, std::size_t n, Vec3f* values) {
                a.colours(ids, n, values);
            });
        for (std::size_t t = 0; t < m; ++t) out[t] = colour(c[t]);
    }
};
template <class Colour>
ColourRead<Colour> colourRead(Colour colour)
{
    return {std::move(colour)};
}

// v, from a set's columns or, for one whose v is the wind at P (smoke, wind_velocity.h), sampled
// a block at a time: the block's positions read together, the wind sampled over them once. The
// wind gives every point the same bits in any batch, so these are the values the steps sampled.
struct VelocityRead {
    // The wind's own work per call (the obstacles at the time, the uniform flows' sums) spread over
    // more points than the other reads' blocks.
    static constexpr std::size_t kBlock = 512;
    UpAxis axis;
    openvdb::Vec3f operator()(const ParticleSet& s, std::size_t i) const
    {
        return vdbVec(toUpAxis(axis, s.velocityAt(i)));
    }
    void block(const ParticleSet* const* sets, const std::uint32_t* index, std::size_t m, openvdb::Vec3f* out) const
    {
        float x[kBlock], y[kBlock], z[kBlock];
        std::uint32_t at[kBlock];
        std::size_t found = 0;
        const WindVelocity* wind = nullptr;
        for (std::size_t t = 0; t < m; ++t) {
            const ParticleSet& s = *sets[t];
            if (s.keepsVelocity() || (wind && !(s.windVelocity() == *wind))) {
                out[t] = (*this)(s, index[t]);
                continue;
            }
            wind = &s.windVelocity();
            const std::size_t i = index[t];
            x[found] = s.px[i], y[found] = s.py[i], z[found] = s.pz[i], at[found++] = static_cast<std::uint32_t>(t);
        }
        if (found == 0) return;
        float ux[kBlock], uy[kBlock], uz[kBlock];
        wind->sample({x, y, z, found}, {ux, uy, uz, found});
        for (std::size_t d = 0; d < found; ++d) out[at[d]] = vdbVec(toUpAxis(axis, Vec3f{ux[d], uy[d], uz[d]}));
    }
};

// P in the written frame (a permutation and a sign change: exact in float).
inline auto positionsOf(const FrameNumbering& sets, UpAxis axis)
{
    return setsAttribute<openvdb::Vec3f>(
        sets,
        [axis](const ParticleSet& s, std::size_t i) {
            return vdbVec(toUpAxis(axis, Vec3f{s.px[i], s.py[i], s.pz[i]}));
        },
        [](const ParticleSet& s, std::size_t i) { touch(s.px, i), touch(s.py, i), touch(s.pz, i); });
}

// The written positions as OpenVDB's converters read them (the PointIndexGrid's `PosType`, the
// point-data converter's `value_type`), each moved by `shift` metres along every axis. Double, so
// the sub-step move is not lost to the rounding of a float coordinate far from the origin.
template <class Positions>
class ShiftedPositions {
public:
    using PosType = openvdb::Vec3d;
    using value_type = openvdb::Vec3d;

    ShiftedPositions(const Positions& positions, double shift) : mPositions(positions), mShift(shift) {}
    std::size_t size() const { return mPositions.size(); }
    void getPos(std::size_t n, openvdb::Vec3d& xyz) const
    {
        openvdb::Vec3f p;
        mPositions.getPos(n, p);
        xyz = openvdb::Vec3d(p) + mShift;
    }

private:
    const Positions& mPositions;
    double mShift;
};

/// Tells a ColumnsWritten of the groups of columns in their order, each once: through(c) tells of
/// every group up to c not told yet, so groups with no attribute of their own (Rotations when no
/// set turns) are told with the next.
class ColumnsAnnouncer {
public:
    explicit ColumnsAnnouncer(ColumnsWritten written) : mWritten(std::move(written)) {}
    void through(FrameColumns last)
    {
        for (; mNext <= static_cast<int>(last); ++mNext)
            if (mWritten) mWritten(static_cast<FrameColumns>(mNext));
    }

private:
    ColumnsWritten mWritten;
    int mNext = 0;
};

/// FixedPointCodec<_, PositionRange> stores s = offset + ½ ∈ [0, 1] (the offset from the voxel
/// centre in voxels) as ⌊s·(2ᵇ − 1)⌋: a truncation. Moving every position up by half a step,
/// ½ voxel/(2ᵇ − 1), before voxels are assigned makes that floor round to nearest: the error is
/// ≤ voxel/(2·(2ᵇ − 1)) per axis and unbiased, not < voxel/(2ᵇ − 1) towards each voxel's lower
/// corner. A point moved across a voxel face lands at the new voxel's −½, the same nearest level.
double roundingShift(PositionCodec codec, double voxelSize);

/// The position attribute's array type for a codec: f(TypedAttributeArray<Vec3f, Codec>{}).
template <class F>
decltype(auto) withPositionArray(PositionCodec codec, F&& f)
{
    namespace vdbp = openvdb::points;
    switch (codec) {
        case PositionCodec::Fixed16:
            return f(static_cast<vdbp::TypedAttributeArray<openvdb::Vec3f, vdbp::FixedPointCodec<false>>*>(nullptr));
        case PositionCodec::Fixed8:
            return f(static_cast<vdbp::TypedAttributeArray<openvdb::Vec3f, vdbp::FixedPointCodec<true>>*>(nullptr));
        case PositionCodec::Float:
            break;
    }
    return f(static_cast<vdbp::TypedAttributeArray<openvdb::Vec3f, vdbp::NullCodec>*>(nullptr));
}

/// Every attribute after P, in the order they are appended: calls
/// `add(name, static_cast<TypedAttributeArray<Value, Codec>*>(nullptr), values, read)` where
/// `values` is a SetsAttribute of the values the points get and `read`, when set, names the
/// columns no attribute after this one reads.
template <class Add>
void forEachFrameAttribute(const FrameNumbering& parts, const CacheOptions& options, Add&& add)
{
    namespace vdbp = openvdb::points;
    using VdbVec3f = openvdb::Vec3f;
    using Read = std::optional<FrameColumns>;
    const UpAxis axis = options.upAxis;
    // A set that finds pscale and Cd from the ids reads its id column until Cd is written.
    bool derived = false;
    for (const FramePart& p : parts) {
        if (p.set->keepsAppearance()) continue;
        if (!p.set->appearance()) throw std::logic_error("a frame's set has neither appearance columns nor emitters");
        derived = true;
    }
    const bool halfVectors = options.velocityCodec == VectorCodec::Half;
    const bool halfScalars = options.scalarCodec == ScalarCodec::Half;
    // TruncateCodec stores IEEE half, rounded to nearest even by Imath's conversion.
    auto floatOrHalf = [&](const char* name, bool half, const auto& values, Read read) {
        using Value = typename std::decay_t<decltype(values)>::value_type;
        if (half) {
            add(name, static_cast<vdbp::TypedAttributeArray<Value, vdbp::TruncateCodec>*>(nullptr), values, read);
        } else {
            add(name, static_cast<vdbp::TypedAttributeArray<Value, vdbp::NullCodec>*>(nullptr), values, read);
        }
    };
    floatOrHalf("v", halfVectors,
                setsAttribute<VdbVec3f>(parts, VelocityRead{axis},
                                        [](const ParticleSet& s, std::size_t i) {
                                            if (s.keepsVelocity())
                                                touch(s.vx, i), touch(s.vy, i), touch(s.vz, i);
                                            else
                                                touch(s.px, i), touch(s.py, i), touch(s.pz, i);
                                        }),
                FrameColumns::Velocities);
    add("id", static_cast<vdbp::TypedAttributeArray<std::int64_t, vdbp::NullCodec>*>(nullptr),
        setsAttribute<std::int64_t>(
            parts, [](const ParticleSet& s, std::size_t i) { return s.id[i]; },
            [](const ParticleSet& s, std::size_t i) { touch(s.id, i); }),
        derived ? Read() : Read(FrameColumns::Ids));
    auto floats = [&](const char* name, Column<float> ParticleSet::*column, Read read) {
        floatOrHalf(name, halfScalars,
                    setsAttribute<float>(
                        parts, [column](const ParticleSet& s, std::size_t i) { return (s.*column)[i]; },
                        [column](const ParticleSet& s, std::size_t i) { touch(s.*column, i); }),
                    read);
    };
    floats("age", &ParticleSet::age, std::nullopt);
    floats("life", &ParticleSet::life, std::nullopt);
    floatOrHalf("pscale", halfScalars,
                setsAttribute<float>(parts, PscaleRead{},
                                     [](const ParticleSet& s, std::size_t i) {
                                         s.keepsAppearance() ? touch(s.pscale, i) : touch(s.id, i);
                                     }),
                derived ? Read() : Read(FrameColumns::Scalars));

    // FixedPointCodec<_, UnitRange> stores c ∈ [0, 1] as ⌊c·(2ᵇ − 1)⌋ and clamps outside it: a
    // truncation. Clamping first (NaN to 0) and adding half a step makes that floor round to
    // nearest, so the error is ≤ 1/(2·(2ᵇ − 1)) and unbiased rather than < 1/(2ᵇ − 1) and always
    // downwards.
    const ColorCodec colours = options.colorCodec;
    auto touchColours = [](const ParticleSet& s, std::size_t i) {
        if (!s.keepsAppearance()) return touch(s.id, i);
        touch(s.cr, i), touch(s.cg, i), touch(s.cb, i);
    };
    if (colours == ColorCodec::Float || colours == ColorCodec::Half) {
        floatOrHalf("Cd", colours == ColorCodec::Half,
                    setsAttribute<VdbVec3f>(parts, colourRead([](const Vec3f& c) { return VdbVec3f(c.x, c.y, c.z); }),
                                            touchColours),
                    FrameColumns::Colours);
    } else {
        const float halfStep = colours == ColorCodec::Unit8 ? 0.5f / 255.0f : 0.5f / 65535.0f;
        const auto rounded = setsAttribute<VdbVec3f>(
            parts, colourRead([halfStep](const Vec3f& c) {
                auto unit = [halfStep](float x) { return (x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f) + halfStep; };
                return VdbVec3f(unit(c.x), unit(c.y), unit(c.z));
            }),
            touchColours);
        if (colours == ColorCodec::Unit8) {
            add("Cd",
                static_cast<vdbp::TypedAttributeArray<VdbVec3f, vdbp::FixedPointCodec<true, vdbp::UnitRange>>*>(
                    nullptr),
                rounded, Read(FrameColumns::Colours));
        } else {
            add("Cd",
                static_cast<vdbp::TypedAttributeArray<VdbVec3f, vdbp::FixedPointCodec<false, vdbp::UnitRange>>*>(
                    nullptr),
                rounded, Read(FrameColumns::Colours));
        }
    }
    if (std::any_of(parts.begin(), parts.end(), [](const FramePart& p) { return p.set->tracksRotation(); })) {
        // The orientation of every set that turns, in the written frame. The others get the
        // engine's identity turned the same way, so every point's orient means one thing: its body
        // frame in the written frame, with an unturned body's z (a leaf's normal) pointing up.
        const Quatf still = toUpAxis(axis, Quatf{});
        // OpenVDB 10 registers no codec for quats but the null one.
        add("orient", static_cast<vdbp::TypedAttributeArray<openvdb::math::Quat<float>, vdbp::NullCodec>*>(nullptr),
            setsAttribute<openvdb::math::Quat<float>>(
                parts,
                [axis, still](const ParticleSet& s, std::size_t i) {
                    const Quatf q =
                        s.tracksRotation() ? toUpAxis(axis, Quatf{s.qw[i], s.qx[i], s.qy[i], s.qz[i]}) : still;
                    return openvdb::math::Quat<float>(q.x, q.y, q.z, q.w);
                },
                [](const ParticleSet& s, std::size_t i) {
                    touch(s.qw, i), touch(s.qx, i), touch(s.qy, i), touch(s.qz, i);
                }),
            Read());
        floatOrHalf("w", halfVectors,
                    setsAttribute<VdbVec3f>(
                        parts,
                        [axis](const ParticleSet& s, std::size_t i) {
                            return s.tracksRotation() ? vdbVec(toUpAxis(axis, Vec3f{s.wx[i], s.wy[i], s.wz[i]}))
                                                      : VdbVec3f(0.0f);
                        },
                        [](const ParticleSet& s, std::size_t i) { touch(s.wx, i), touch(s.wy, i), touch(s.wz, i); }),
                    FrameColumns::Rotations);
    }
    if (std::any_of(parts.begin(), parts.end(), [](const FramePart& p) { return p.set->tracksHits(); })) {
        // Houdini's hit attributes, in the written frame like P and v; a point that met nothing in
        // the frame (or of a set that keeps no hits) has hittime −1 and zeros. hitpos and hittime
        // are always float: half a float's bits would lose centimetres and frames.
        auto hitVector = [&](Column<float> ParticleSet::*x, Column<float> ParticleSet::*y,
                             Column<float> ParticleSet::*z) {
            return setsAttribute<VdbVec3f>(
                parts,
                [axis, x, y, z](const ParticleSet& s, std::size_t i) {
                    return s.tracksHits() ? vdbVec(toUpAxis(axis, Vec3f{(s.*x)[i], (s.*y)[i], (s.*z)[i]}))
                                          : VdbVec3f(0.0f);
                },
                [x, y, z](const ParticleSet& s, std::size_t i) { touch(s.*x, i), touch(s.*y, i), touch(s.*z, i); });
        };
        using S = ParticleSet;
        add("hitpos", static_cast<vdbp::TypedAttributeArray<VdbVec3f, vdbp::NullCodec>*>(nullptr),
            hitVector(&S::hitpx, &S::hitpy, &S::hitpz), Read());
        floatOrHalf("hitnml", halfVectors, hitVector(&S::hitnx, &S::hitny, &S::hitnz), Read());
        floatOrHalf("hitv", halfVectors, hitVector(&S::hitvx, &S::hitvy, &S::hitvz), Read());
        add("hittime", static_cast<vdbp::TypedAttributeArray<float, vdbp::NullCodec>*>(nullptr),
            setsAttribute<float>(
                parts,
                [](const ParticleSet& s, std::size_t i) { return s.tracksHits() ? s.hittime[i] : ParticleSet::kNoHit; },
                [](const ParticleSet& s, std::size_t i) { touch(s.hittime, i); }),
            Read(FrameColumns::Hits));
    }
}

}  // namespace windfx
