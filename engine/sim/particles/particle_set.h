#pragma once
// The particles of a simulation as structure-of-arrays columns, one column per attribute, so
// each hot loop streams only the columns it uses: the schemes the state (positions, velocities,
// the staggered drift, orientations and spins); the cold columns (life, pscale, colour) only
// emission, reaping and the cache. `id` is read by the integrators where randomness is a
// function of identity (the dust's Brownian kicks, a newborn leaf's orientation and spin) and by partner forces,
// which pair births 2k and 2k + 1. The hit columns, kept only for `[cache] hit_attributes`, are
// written by the collisions and read only by the cache.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/mapped_allocator.h"
#include "core/vec3.h"
#include "emitters/births.h"
#include "emitters/particle_appearance.h"
#include "engine/sim/particles/wind_velocity.h"

namespace windfx {

class ParticleSet {
public:
    // Hot: integrated state.
    Column<float> px, py, pz;  // m, position P
    // Velocity v (m/s): for second-order kinds integrated state, at half steps between frames when
    // staggered; for smoke the wind at P, held only within a frame (see keepsVelocity).
    Column<float> vx, vy, vz;
    // Staggered schemes only (see tracksDrift): each particle's last position step, s.
    Column<float> drift;
    // Kinds with an orientation only (see tracksRotation): the unit quaternion `orient` that turns
    // the body frame (the leaf's normal is its z axis) into the world, and the angular velocity
    // `w` (rad/s, world frame).
    Column<float> qw, qx, qy, qz;
    Column<float> wx, wy, wz;
    // Hits only (see tracksHits): where, on what surface and when the particle last met an
    // obstacle in the current frame (Houdini's hitpos, hitnml, hitv, hittime; CollisionHit).
    // hittime = kNoHit and zeros for one that met none; reset at the start of every frame.
    Column<float> hitpx, hitpy, hitpz;  // m, hitpos
    Column<float> hitnx, hitny, hitnz;  // unit outward normal, hitnml
    Column<float> hitvx, hitvy, hitvz;  // m/s, the surface's velocity there and then, hitv
    Column<float> hittime;              // s
    // Cold: read and written once per step or per frame.
    Column<float> age;   // s since birth
    Column<float> life;  // s, dies when age >= life
    // Kept only when the set does not derive them from the ids (see keepsAppearance): read them
    // through pscaleAt and colourAt.
    Column<float> pscale;      // m
    Column<float> cr, cg, cb;  // colour Cd, linear RGB
    Column<std::int64_t> id;   // unique, stable for a particle's life; names the emitter (emitterAt)

    /// hittime of a particle that met no obstacle in the frame.
    static constexpr float kNoHit = -1.0f;

    /// Keeps the `drift` column, which only staggered schemes need, the orientation columns,
    /// which only kinds that turn need, and the hit columns, which only caches that write hits need.
    /// A set that does not keep its appearance (pscale and Cd) finds it from the ids, once given
    /// the emitters' ParticleAppearance (deriveAppearance).
    explicit ParticleSet(bool tracksDrift = false, bool tracksRotation = false, bool tracksHits = false,
                         bool keepsAppearance = true)
        : mTracksDrift(tracksDrift),
          mTracksRotation(tracksRotation),
          mTracksHits(tracksHits),
          mKeepsAppearance(keepsAppearance)
    {
    }
    /// Which columns a set keeps, for operations on the same columns of several sets.
    struct Columns {
        bool drift = false, rotation = false, hits = false, appearance = true, velocity = true;
    };
    Columns columns() const { return {mTracksDrift, mTracksRotation, mTracksHits, mKeepsAppearance, mKeepsVelocity}; }
    bool tracksDrift() const { return mTracksDrift; }
    bool tracksRotation() const { return mTracksRotation; }
    bool tracksHits() const { return mTracksHits; }
    bool keepsAppearance() const { return mKeepsAppearance; }
    /// False for a set whose v is the wind at P (smoke between frames): it holds no velocity
    /// columns and finds v through windVelocity() (wind_velocity.h).
    bool keepsVelocity() const { return mKeepsVelocity; }
    const WindVelocity& windVelocity() const { return mWindVelocity; }
    /// Drops the velocity columns: from now on v is found from P by `velocity`.
    void findVelocityFromWind(const WindVelocity& velocity);
    /// The reverse: samples v into velocity columns of its own and keeps them (a copy that must
    /// not depend on its simulation's wind).
    void keepVelocityOfTheWind();
    /// For the length of a frame: a set that finds v from the wind takes `x`, `y`, `z` (a lent
    /// scratch's) as its velocity columns, sized to its particles, their values unspecified...
    void borrowVelocityColumns(Column<float>& x, Column<float>& y, Column<float>& z);
    /// ... and gives them back at the frame's end, v from then on found from P by `velocity`.
    void returnVelocityColumns(Column<float>& x, Column<float>& y, Column<float>& z, const WindVelocity& velocity);
    /// Drops the pscale and colour columns: from now on they are found from the ids (a
    /// simulation's particles, whose emitters drew them at known places).
    void deriveAppearance(std::shared_ptr<const ParticleAppearance> appearance);
    /// What a set that does not keep its appearance finds it with; null for one that keeps it, or
    /// read from a resume state and not yet handed to its simulation.
    const std::shared_ptr<const ParticleAppearance>& appearance() const { return mAppearance; }
    /// Particle i's pscale (m) and colour, from the columns or from its id.
    float pscaleAt(std::size_t i) const { return mKeepsAppearance ? pscale[i] : mAppearance->pscale(id[i]); }
    Vec3f colourAt(std::size_t i) const
    {
        return mKeepsAppearance ? Vec3f{cr[i], cg[i], cb[i]} : mAppearance->colour(id[i]);
    }
    /// Particle i's velocity (m/s), from the columns or from the wind at its position.
    Vec3f velocityAt(std::size_t i) const;
    /// Starts or stops keeping the hit columns: started, every particle has no hit.
    void setTracksHits(bool tracksHits);
    /// Every particle back to no hit (the start of a frame); nothing when hits are not kept.
    void clearHits();

    /// The scene index of particle i's emitter, from its id (births.h): 2 bytes a particle less,
    /// in the simulation and in every copy of a frame.
    std::uint32_t emitterAt(std::size_t i) const { return emitterOfId(id[i]); }

    std::size_t size() const { return id.size(); }
    bool empty() const { return id.empty(); }
    /// New particles have no hit.
    void resize(std::size_t n);
    void reserve(std::size_t n);

    Vec3Span<float> positions() { return {px.data(), py.data(), pz.data(), size()}; }
    Vec3Span<const float> positions() const { return {px.data(), py.data(), pz.data(), size()}; }
    Vec3Span<float> velocities() { return {vx.data(), vy.data(), vz.data(), size()}; }
    Vec3Span<const float> velocities() const { return {vx.data(), vy.data(), vz.data(), size()}; }

    /// Removes every particle whose `dead` flag is set, filling each hole with the last
    /// survivor: the order changes, but the layout after removal depends only on which
    /// particles died, never on the schedule. Returns the number removed.
    std::size_t removeIf(const std::vector<std::uint8_t>& dead);

    /// Appends copies of every particle of `other` (which keeps the same columns).
    void append(const ParticleSet& other);
    /// Becomes a copy of the particles of `parts`, one set after the other (which keep the same
    /// columns), in the memory its columns already hold when it is enough: a copy made every frame
    /// reuses the last one's pages instead of faulting in new ones. The columns are copied in
    /// parallel, each part's into its own range.
    void assignConcatenation(const std::vector<const ParticleSet*>& parts);
    /// The particles of `parts`, one set after the other, moved column by column: each part's
    /// column is freed once it is copied, so the parts and the whole never both hold every column.
    /// The parts are left empty.
    static ParticleSet gather(const std::vector<ParticleSet*>& parts);
    /// The reverse of gather: parts[i] gets the next counts[i] particles, column by column, and
    /// this set is left empty. The counts must add up to size().
    void scatter(const std::vector<ParticleSet*>& parts, const std::vector<std::size_t>& counts);

    /// One line per particle, for test failures and debugging.
    std::string describe(std::size_t maxParticles = 8) const;

    /// Calls f(column) for every column, so operations on all columns cannot miss one.
    template <class F>
    void forEachColumn(F&& f)
    {
        f(px), f(py), f(pz);
        if (mKeepsVelocity) f(vx), f(vy), f(vz);
        f(age), f(life);
        if (mKeepsAppearance) f(pscale), f(cr), f(cg), f(cb);
        f(id);
        if (mTracksDrift) f(drift);
        if (mTracksRotation) f(qw), f(qx), f(qy), f(qz), f(wx), f(wy), f(wz);
        if (mTracksHits) forEachHitColumnMember([&](auto member) { f(this->*member); });
    }
    template <class F>
    void forEachColumn(F&& f) const
    {
        const_cast<ParticleSet*>(this)->forEachColumn([&](const auto& column) { f(column); });
    }

    /// Calls f(&ParticleSet::column) for every column a set with these columns keeps, in
    /// forEachColumn's order: for operations on the same column of several sets.
    template <class F>
    static void forEachColumnMember(Columns c, F&& f)
    {
        using S = ParticleSet;
        f(&S::px), f(&S::py), f(&S::pz);
        if (c.velocity) f(&S::vx), f(&S::vy), f(&S::vz);
        f(&S::age), f(&S::life);
        if (c.appearance) f(&S::pscale), f(&S::cr), f(&S::cg), f(&S::cb);
        f(&S::id);
        if (c.drift) f(&S::drift);
        if (c.rotation) f(&S::qw), f(&S::qx), f(&S::qy), f(&S::qz), f(&S::wx), f(&S::wy), f(&S::wz);
        if (c.hits) forEachHitColumnMember(f);
    }
    /// The same for the hit columns alone, hittime last.
    template <class F>
    static void forEachHitColumnMember(F&& f)
    {
        using S = ParticleSet;
        f(&S::hitpx), f(&S::hitpy), f(&S::hitpz), f(&S::hitnx), f(&S::hitny), f(&S::hitnz);
        f(&S::hitvx), f(&S::hitvy), f(&S::hitvz), f(&S::hittime);
    }

private:
    bool mTracksDrift = false;
    bool mTracksRotation = false;
    bool mTracksHits = false;
    bool mKeepsAppearance = true;
    bool mKeepsVelocity = true;
    std::shared_ptr<const ParticleAppearance> mAppearance;
    WindVelocity mWindVelocity;
};

}  // namespace windfx
