#include "fields/wind_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "core/preset_table.h"
#include "fields/obstacle_gauge.h"

namespace windfx {

WindField::WindField(std::vector<WindPrimitive> primitives)
{
    for (WindPrimitive& p : primitives) mTerms.push_back(WindTerm{std::move(p), TimeWindow{}, std::nullopt});
    prepare();
}

WindField::WindField(std::vector<WindTerm> terms, std::vector<Obstacle> obstacles)
    : mTerms(std::move(terms)), mObstacles(std::move(obstacles))
{
    prepare();
}

namespace {

// The middle of the three half extents: the flux an obstacle turns aside is about U times its
// cross-section, and the smaller of the two extents across the flow sets how far it has to go
// round; over every direction of flow that is at most the middle extent.
double obstacleSize(const Vec3d& half)
{
    double e[3] = {half.x, half.y, half.z};
    std::sort(e, e + 3);
    return e[1];
}

// A term's image in the ground plane z = h (wind_field.h): ψ'(x) = −M ψ(M x). (A line vortex
// carries its own, LineVortex::setGroundImage.)
WindTerm mirroredTerm(const WindTerm& term, double h)
{
    WindTerm image = term;
    if (term.bounds) image.bounds = term.bounds->mirroredIn(h);
    std::visit(
        [&](const auto& p) {
            using P = std::decay_t<decltype(p)>;
            if constexpr (std::is_same_v<P, VortexRing>) {
                // −M ((a × y) G) = (M a × M y) G: the mirrored ring, the same way round.
                VortexRingDef def = p.def();
                def.axis = mirroredAxis(def.axis, h);
                image.primitive = VortexRing(def);
            } else if constexpr (std::is_same_v<P, DustDevil>) {
                // The swirl is a F (turns the other way), the updraft (a × y) G (the same way).
                DustDevilDef def = p.def();
                def.axis = mirroredAxis(def.axis, h);
                def.swirlSpeed = -def.swirlSpeed;
                DustDevil d(def);
                d.setCut(p.cut());
                image.primitive = d;
            }
        },
        term.primitive);
    return image;
}

// s = ramp(d_j / (d_i + d_j)) (addRigidMotion) and its derivatives from the distances' jets: with
// S = d_i + d_j and r = d_j / S,  ∇r = (∇d_j − r ∇S) / S,  ∇²r = (∇²d_j − r ∇²S − ∇r ∇Sᵀ − ∇S ∇rᵀ) / S.
// 0 inside solid j, 1 inside solid i (r ≥ 1 there).
template <class T>
void relativeRamp(const ScalarJetBlock<T>& di, const ScalarJetBlock<T>& dj, std::size_t n, JetOrder order,
                  ScalarJetBlock<T>& s)
{
    for (std::size_t p = 0; p < n; ++p) {
        const T a = di.value[p], b = dj.value[p], S = a + b;
        for (int k = 0; k < 3; ++k) s.grad[k][p] = T(0);
        for (int k = 0; k < 6; ++k) s.hess[k][p] = T(0);
        if (!(b > T(0))) {
            s.value[p] = T(0);
            continue;
        }
        if (!(a > T(0)) || !(S > T(0))) {
            s.value[p] = T(1);
            continue;
        }
        const T r = b / S;
        const Profile<T> f = obstacleRamp(r);
        s.value[p] = f.f;
        T gr[3], gS[3];
        for (int k = 0; k < 3; ++k) {
            gS[k] = di.grad[k][p] + dj.grad[k][p];
            gr[k] = (dj.grad[k][p] - r * gS[k]) / S;
            s.grad[k][p] = f.df * gr[k];
        }
        if (order != JetOrder::Second) continue;
        for (int j = 0; j < 3; ++j)
            for (int k = j; k < 3; ++k) {
                const int h = hessianIndex(j, k);
                const T hr = (dj.hess[h][p] - r * (di.hess[h][p] + dj.hess[h][p]) - gr[j] * gS[k] - gS[j] * gr[k]) / S;
                s.hess[h][p] = f.ddf * gr[j] * gr[k] + f.df * hr;
            }
    }
}

}  // namespace

void WindField::prepare()
{
    mGround.reset();
    for (const Obstacle& o : mObstacles) {
        if (const auto* g = std::get_if<GroundObstacle>(&o.shape); g && !mGround)
            mGround = Ground{g->height, o.influence};
    }
    // Ramp distances (obstacles.h): at least the influence, and at least what keeps the flux a
    // breeze pushes round the obstacle slow. At the surface the ramp makes ramp'(0)/d0 · n × ψ
    // from the potential ψ the gauge leaves there; a breeze of U leaves U · r (r = breezeResidual,
    // ½ R round a sphere, the whole half-width round a long column), and with r ≤ kRampPerSize d0
    // the ramp's profile peaks at 2.1 U (2.56 at r = d0).
    //
    // Obstacles whose gauge blends would reach into each other's ramp zones share one gauge
    // centre (a cluster): in a blend between two fits the gauge field carries (P_i − P_j) ∇W,
    // and a ramp there turns it into a jet (the courtyard's roof, 31 m/s beside its tree). The
    // cluster's fit spans all its members, and each member's ramp distance follows from the
    // potential that fit leaves on its own surface. The lattices depend on d0, and clusters grow
    // with d0, so this settles in a few rounds.
    mSolids.clear();
    const double groundHeight = mGround ? mGround->height : 0.0, groundRamp = mGround ? mGround->ramp : 0.0;
    struct Solid {
        std::size_t index;
        Vec3d centre, half;
        double radius;               // bounding sphere
        std::vector<Vec3d> surface;  // where the residual is measured
    };
    std::vector<Solid> solids;
    mMoving.clear();
    // d0 from the potential the fit about `c` leaves on the surface points.
    auto setRamp = [&](Obstacle& o, const GaugeCentre& c, const std::vector<Vec3d>& surface) {
        double ramp = breezeResidual(c, surface) / kRampPerSize;
        // A level set's band must hold true distances across the whole ramp, and a band is
        // voxels: a terrain 100 m wide would ask for tens of metres of band. Past
        // kLevelSetRampVoxels the ramp stays thinner (fields/obstacles.h).
        if (const auto* levelSet = std::get_if<LevelSetObstacle>(&o.shape))
            ramp = std::min(ramp, kLevelSetRampVoxels * levelSet->voxelSize());
        o.rampLength = std::max(o.influence, ramp);
    };
    for (std::size_t i = 0; i < mObstacles.size(); ++i) {
        Obstacle& o = mObstacles[i];
        // A moving obstacle's ramp is set where its motion begins (a sequence's: its first frame,
        // whose rest shape also sizes its gauge lattice).
        const Obstacle start = o.posedAt(o.startTime());
        Vec3d centre, half;
        if (!obstacleBox(start, centre, half)) {
            o.rampLength = o.influence;
            continue;
        }
        mSolids.push_back(i);
        const auto* sphere = std::get_if<SphereObstacle>(&o.shape);
        Vec3d restCentre, restHalf;
        obstacleBox(o, restCentre, restHalf);
        const double radius = sphere ? sphere->radius : length(restHalf);
        o.rampLength = std::max(o.influence, kRampPerSize * obstacleSize(restHalf));
        if (!o.moves()) {
            solids.push_back({i, centre, half, radius, residualSamples(o)});
            continue;
        }
        // Its own lattice, never a cluster's: its neighbours change as it moves.
        const MovingGauge gauge{mSolids.size() - 1, o.motion.turns() ? radius * Vec3d{1.0, 1.0, 1.0} : restHalf,
                                radius};
        mMoving.push_back(gauge);
        const std::vector<Vec3d> surface = residualSamples(start);
        for (int pass = 0; pass < 2; ++pass)
            setRamp(o,
                    gaugeCentre(centre, gauge.latticeHalf, radius, o.rampLength, mGround.has_value(), groundHeight,
                                groundRamp),
                    surface);
    }
    std::vector<std::vector<std::size_t>> clusters;  // indices into solids
    for (std::size_t k = 0; k < solids.size(); ++k) clusters.push_back({k});
    auto clusterCentre = [&](const std::vector<std::size_t>& members) {
        Vec3d lo = solids[members[0]].centre - solids[members[0]].half;
        Vec3d hi = solids[members[0]].centre + solids[members[0]].half;
        double d0 = 0.0;
        for (std::size_t k : members) {
            const Solid& m = solids[k];
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], m.centre[a] - m.half[a]);
                hi[a] = std::max(hi[a], m.centre[a] + m.half[a]);
            }
            d0 = std::max(d0, mObstacles[m.index].rampLength);
        }
        const Vec3d half = 0.5 * (hi - lo);
        const double radius = members.size() == 1 ? solids[members[0]].radius : length(half);
        return gaugeCentre(0.5 * (lo + hi), half, radius, d0, mGround.has_value(), groundHeight, groundRamp);
    };
    std::vector<GaugeCentre> centres;
    for (int round = 0; round < 8; ++round) {
        centres.clear();
        for (const std::vector<std::size_t>& members : clusters) {
            for (int pass = 0; pass < 2; ++pass) {
                const GaugeCentre c = clusterCentre(members);
                for (std::size_t k : members) setRamp(mObstacles[solids[k].index], c, solids[k].surface);
            }
            centres.push_back(clusterCentre(members));
        }
        // Merge every pair where one's blend ball reaches the other's ramp zone.
        bool merged = false;
        for (std::size_t a = 0; a < clusters.size() && !merged; ++a) {
            for (std::size_t b = 0; b < clusters.size() && !merged; ++b) {
                if (a == b) continue;
                for (std::size_t k : clusters[b]) {
                    const Solid& m = solids[k];
                    const double d0 = mObstacles[m.index].rampLength;
                    Vec3d gap;
                    for (int i = 0; i < 3; ++i)
                        gap[i] = std::max(std::abs(centres[a].centre[i] - m.centre[i]) - m.half[i] - d0, 0.0);
                    if (length(gap) < centres[a].outer) {
                        clusters[a].insert(clusters[a].end(), clusters[b].begin(), clusters[b].end());
                        clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(b));
                        merged = true;
                        break;
                    }
                }
            }
        }
        if (!merged) break;
    }
    for (std::size_t i : mSolids) {
        Obstacle& o = mObstacles[i];
        if (auto* levelSet = std::get_if<LevelSetObstacle>(&o.shape)) levelSet->widenBand(o.rampLength);
    }
    // Smallest reach first: the blend gives earlier centres priority (obstacle_gauge.h).
    std::stable_sort(centres.begin(), centres.end(),
                     [](const GaugeCentre& a, const GaugeCentre& b) { return a.inner < b.inner; });
    mGaugeCentres = std::move(centres);

    // The terms as they meet the ground (wind_field.h).
    mWalled.clear();
    mRamped.clear();
    const double h = mGround ? mGround->height : 0.0;
    Vec3d meanWind{0.0, 0.0, 0.0};
    for (const WindTerm& user : mTerms) {
        WindTerm term = user;
        if (auto* uniform = std::get_if<UniformFlow>(&term.primitive)) {
            UniformFlowDef def = uniform->def();
            if (mGround) def.velocity.z = 0.0;
            UniformFlow flow(def);
            // The origin of ½ U × (x − o): on the ground, where the breeze then has no tangential
            // potential; a bounded flow's at its region's centre. Near obstacles the gauge field
            // re-centres the whole sum (obstacle_gauge.h).
            flow.setGaugeOrigin(term.bounds ? term.bounds->def().center : Vec3d{0.0, 0.0, h});
            if (mGround && !term.bounds) flow.setGroundGauge(h);
            term.primitive = flow;
            meanWind = meanWind + def.velocity;
            (mGround ? mRamped : mWalled).push_back(term);
            continue;
        }
        if (std::holds_alternative<CurlNoise>(term.primitive)) {
            (mGround ? mRamped : mWalled).push_back(term);
            continue;
        }
        if (mGround) {
            if (auto* vortex = std::get_if<LineVortex>(&term.primitive)) {
                vortex->setCut(groundCut(vortex->def().axis, h, vortex->def().coreRadius, 1.0));
            } else if (auto* devil = std::get_if<DustDevil>(&term.primitive)) {
                devil->setCut(groundCut(devil->def().axis, h, devil->def().coreRadius, 1.0));
            }
        }
        if (auto* vortex = std::get_if<LineVortex>(&term.primitive); vortex && mGround) {
            vortex->setGroundImage(h);  // it carries its own image (one pass for a horizontal one)
            mWalled.push_back(term);
            continue;
        }
        mWalled.push_back(term);
        if (mGround) mWalled.push_back(mirroredTerm(term, h));
    }
    for (std::vector<WindTerm>* list : {&mWalled, &mRamped}) {
        for (WindTerm& term : *list) {
            if (auto* noise = std::get_if<CurlNoise>(&term.primitive)) noise->setMeanWind(meanWind);
        }
    }
}

namespace {

// Whether a term of weight w adds to the jet accumulateTerms builds.
bool contributes(const WindTerm& t, double w, bool withNoise, bool withUnboundedUniform)
{
    if (w == 0.0 || (!withNoise && std::holds_alternative<CurlNoise>(t.primitive))) return false;
    return withUnboundedUniform || t.bounds || !std::holds_alternative<UniformFlow>(t.primitive);
}

}  // namespace

template <class T>
void WindField::accumulateTerms(const std::vector<WindTerm>& terms, double time, const PositionBlock<T>& block,
                                JetOrder order, PotentialJetBlock<T>& jet, bool withNoise,
                                bool withUnboundedUniform) const
{
    const std::size_t n = block.count;
    PotentialJetBlock<T> term;
    ScalarJetBlock<T> mask;
    auto accumulate = [&](const WindPrimitive& primitive, PotentialJetBlock<T>& into) {
        std::visit(
            [&](const auto& p) {
                if (order == JetOrder::Second) {
                    p.template accumulate<JetOrder::Second>(block, time, into);
                } else {
                    p.template accumulate<JetOrder::First>(block, time, into);
                }
            },
            primitive);
    };
    for (const WindTerm& t : terms) {
        const double w = t.window.weight(time);
        if (!contributes(t, w, withNoise, withUnboundedUniform)) continue;
        if (w == 1.0 && !t.bounds) {
            accumulate(t.primitive, jet);
            continue;
        }
        term.clear(n, order);
        accumulate(t.primitive, term);
        if (t.bounds) {
            t.bounds->evaluateAt(time, block, order, mask);
            multiplyJet(term, mask, order);
        }
        addScaledJet(jet, term, T(w), order);
    }
}

template <class T>
void WindField::evaluateFreeJet(double time, const PositionBlock<T>& block, JetOrder order, PotentialJetBlock<T>& jet,
                                PotentialJetBlock<T>* ramped, bool withNoise, bool withUnboundedUniform) const
{
    const std::size_t n = block.count;
    jet.clear(n, order);
    accumulateTerms(mWalled, time, block, order, jet, withNoise, withUnboundedUniform);
    if (mRamped.empty()) {
        if (ramped) ramped->clear(n, order);
        return;
    }
    if (ramped) {
        if constexpr (std::is_same_v<T, float>) {
            // Most scenes' ramped part is their curl noise alone (the unbounded breezes are the
            // finish's): it sets the jet rather than adding to a zeroed one.
            const WindTerm* only = nullptr;
            int count = 0;
            for (const WindTerm& t : mRamped)
                if (contributes(t, t.window.weight(time), withNoise, withUnboundedUniform)) only = &t, ++count;
            const CurlNoise* noise = count == 1 ? std::get_if<CurlNoise>(&only->primitive) : nullptr;
            if (order == JetOrder::First && noise && !only->bounds && only->window.weight(time) == 1.0) {
                noise->setFirst(block, time, *ramped);
                return;
            }
        }
        ramped->clear(n, order);
        accumulateTerms(mRamped, time, block, order, *ramped, withNoise, withUnboundedUniform);
        return;
    }
    PotentialJetBlock<T> part;
    part.clear(n, order);
    accumulateTerms(mRamped, time, block, order, part, withNoise, withUnboundedUniform);
    // The ground's still layer: A(z) = ramp((z − h)/d0), ∇A = A' ẑ, ∇²A = A'' ẑẑᵀ.
    ScalarJetBlock<T> ramp;
    const T h = T(mGround->height), inv = T(1) / T(mGround->ramp);
    for (std::size_t p = 0; p < n; ++p) {
        const Profile<T> r = obstacleRamp((block.z[p] - h) * inv);
        ramp.value[p] = r.f;
        ramp.grad[0][p] = T(0), ramp.grad[1][p] = T(0), ramp.grad[2][p] = r.df * inv;
        for (int k = 0; k < 6; ++k) ramp.hess[k][p] = T(0);
        ramp.hess[hessianIndex(2, 2)][p] = r.ddf * inv * inv;
    }
    multiplyJet(part, ramp, order);
    addScaledJet(jet, part, T(1), order);
}

std::shared_ptr<const WindField::ObstaclesAt> WindField::obstaclesAt(double time) const
{
    static const auto none = std::make_shared<const ObstaclesAt>();
    if (mSolids.empty()) return none;
    GaugeCache& cache = mGaugeCache;
    {
        std::lock_guard<std::mutex> lock(cache.mutex);
        for (std::size_t i = 0; i < GaugeCache::kEntries; ++i)
            if (cache.fits[i] && cache.times[i] == time) return cache.fits[i];
    }
    auto at = std::make_shared<const ObstaclesAt>(computeObstaclesAt(time));
    std::lock_guard<std::mutex> lock(cache.mutex);
    cache.times[cache.next] = time;
    cache.fits[cache.next] = at;
    cache.next = (cache.next + 1) % GaugeCache::kEntries;
    return at;
}

WindField::ObstaclesAt WindField::computeObstaclesAt(double time) const
{
    ObstaclesAt at;
    for (std::size_t i : mSolids) at.solids.push_back(mObstacles[i].posedAt(time));
    for (std::size_t k = 0; k < at.solids.size(); ++k) {
        if (const std::optional<ObstacleKernel> kernel = obstacleKernel(at.solids[k])) {
            at.obstacleKernels.push_back(*kernel);
        } else {
            at.rampedApart.push_back(k);
        }
    }
    // The moving solids' gauge centres where they are now, among the still ones by reach.
    std::vector<GaugeCentre> moving;
    moving.reserve(mMoving.size());
    const double groundHeight = mGround ? mGround->height : 0.0, groundRamp = mGround ? mGround->ramp : 0.0;
    for (const MovingGauge& m : mMoving) {
        const Obstacle& o = at.solids[m.solid];
        Vec3d centre, half;
        obstacleBox(o, centre, half);
        GaugeCentre c = gaugeCentre(centre, m.latticeHalf, m.radius, o.rampDistance(), mGround.has_value(),
                                    groundHeight, groundRamp, false);
        {
            // The solve depends on the lattice's shape alone: one per shape, not one per time.
            std::lock_guard<std::mutex> lock(m.solves->mutex);
            for (const GaugeCentre& known : m.solves->shapes)
                if (known.grounded == c.grounded && known.fitHalf.x == c.fitHalf.x && known.fitHalf.y == c.fitHalf.y &&
                    known.fitHalf.z == c.fitHalf.z)
                    c.fit = known.fit;
            if (!c.fit) {
                c.fit = gaugeFitSolve(c);
                if (m.solves->shapes.size() < 8) m.solves->shapes.push_back(c);
            }
        }
        moving.push_back(std::move(c));
        // A sequence's own motion is fitted to its surface's (LevelSetObstacle::fitRigidMotion).
        const RigidState state = o.carriedMotion();
        const Vec3d origin =
            moving.back().grounded ? Vec3d{state.centre.x, state.centre.y, groundHeight} : state.centre;
        at.rigid.push_back({m.solid, origin, state.velocity + cross(state.spin, origin - state.centre), state.spin});
    }
    std::vector<const GaugeCentre*> centres;
    for (const GaugeCentre& c : mGaugeCentres) centres.push_back(&c);
    for (const GaugeCentre& c : moving) centres.push_back(&c);
    std::stable_sort(centres.begin(), centres.end(),
                     [](const GaugeCentre* a, const GaugeCentre* b) { return a->inner < b->inner; });
    if (centres.empty()) return at;
    // Every centre's fit points in one list, evaluated a block at a time.
    const std::size_t total = centres.size() * kGaugeFitPoints;
    std::vector<double> x(total), y(total), z(total);
    for (std::size_t i = 0; i < total; ++i) {
        const Vec3d p = centres[i / kGaugeFitPoints]->fitPoint(static_cast<int>(i % kGaugeFitPoints));
        x[i] = p.x, y[i] = p.y, z[i] = p.z;
    }
    std::vector<Vec3d> psi(total);
    PotentialJetBlock<double> jet;
    for (std::size_t begin = 0; begin < total; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, total - begin);
        evaluateFreeJet(time, PositionBlock<double>{&x[begin], &y[begin], &z[begin], n}, JetOrder::First, jet,
                        static_cast<PotentialJetBlock<double>*>(nullptr), false);
        for (std::size_t i = 0; i < n; ++i) psi[begin + i] = {jet.psi[0][i], jet.psi[1][i], jet.psi[2][i]};
    }
    at.expansions.reserve(centres.size());
    for (std::size_t c = 0; c < centres.size(); ++c)
        at.expansions.push_back(fitGauge(*centres[c], &psi[c * kGaugeFitPoints]));
    for (const GaugeExpansion& e : at.expansions) at.kernels.push_back(gaugeKernel(e));
    return at;
}

std::vector<Obstacle> WindField::posedObstacles(double time) const
{
    std::vector<Obstacle> posed;
    posed.reserve(mObstacles.size());
    for (const Obstacle& o : mObstacles) posed.push_back(o.posedAt(time));
    return posed;
}

template <class T>
bool WindField::addRigidMotion(const ObstaclesAt& at, const PositionBlock<T>& block, JetOrder order,
                               PotentialJetBlock<T>& jet) const
{
    bool any = false;
    const bool second = order == JetOrder::Second;
    for (const RigidMotion& m : at.rigid) {
        ScalarJetBlock<T> a;
        at.solids[m.solid].ramp(block, order, a);
        // Only where a < 1 (within the ramp distance) is B ≠ 0: the rest of the block is skipped.
        std::size_t index[kJetBlock], count = 0;
        for (std::size_t p = 0; p < block.count; ++p)
            if (a.value[p] < T(1)) index[count++] = p;
        if (count == 0) continue;
        any = true;
        T near[3][kJetBlock];
        for (std::size_t q = 0; q < count; ++q)
            near[0][q] = block.x[index[q]], near[1][q] = block.y[index[q]], near[2][q] = block.z[index[q]];
        const PositionBlock<T> nearBlock{near[0], near[1], near[2], count};
        // B = (1 − a_i) Π_{j≠i} s_ij with s_ij = ramp(d_j / (d_i + d_j)): 0 on solid j's surface
        // and inside it, so the rigid motion never pushes air through a neighbour, and 1 on solid
        // i's own surface however near j stands (j's own ramp a_j would not be 1 there).
        ScalarJetBlock<T> B, factor, di, dj;
        B.setOne(count);
        at.solids[m.solid].signedDistance(nearBlock, order, di);
        for (std::size_t j = 0; j < at.solids.size(); ++j) {
            if (j == m.solid) continue;
            at.solids[j].signedDistance(nearBlock, order, dj);
            relativeRamp(di, dj, count, order, factor);
            multiplyScalarJet(B, factor, count, order);
        }
        for (std::size_t q = 0; q < count; ++q) {
            const std::size_t p = index[q];
            factor.value[q] = T(1) - a.value[p];
            for (int i = 0; i < 3; ++i) factor.grad[i][q] = -a.grad[i][p];
            for (int h = 0; h < 6; ++h) factor.hess[h][q] = second ? -a.hess[h][p] : T(0);
        }
        multiplyScalarJet(B, factor, count, order);
        // ψ_r = ½ V' × y − ½ |y|² ω:  ∂_j ψ_r,l = ½ ε_ljm... written out below;  ∂_jk ψ_r,l = −δ_jk ω_l.
        const T V[3] = {T(m.velocity.x), T(m.velocity.y), T(m.velocity.z)};
        const T w[3] = {T(m.spin.x), T(m.spin.y), T(m.spin.z)};
        const T o[3] = {T(m.origin.x), T(m.origin.y), T(m.origin.z)};
        for (std::size_t q = 0; q < count; ++q) {
            const std::size_t p = index[q];
            const T y[3] = {near[0][q] - o[0], near[1][q] - o[1], near[2][q] - o[2]};
            const T y2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
            const T psi[3] = {T(0.5) * (V[1] * y[2] - V[2] * y[1]) - T(0.5) * y2 * w[0],
                              T(0.5) * (V[2] * y[0] - V[0] * y[2]) - T(0.5) * y2 * w[1],
                              T(0.5) * (V[0] * y[1] - V[1] * y[0]) - T(0.5) * y2 * w[2]};
            // ½ ∂_j (V' × y)_l: the antisymmetric matrix of ½ V'.
            const T half[3][3] = {{T(0), -T(0.5) * V[2], T(0.5) * V[1]},
                                  {T(0.5) * V[2], T(0), -T(0.5) * V[0]},
                                  {-T(0.5) * V[1], T(0.5) * V[0], T(0)}};
            T grad[3][3];
            for (int l = 0; l < 3; ++l)
                for (int j = 0; j < 3; ++j) grad[l][j] = half[l][j] - y[j] * w[l];
            const T b = B.value[q], db[3] = {B.grad[0][q], B.grad[1][q], B.grad[2][q]};
            for (int l = 0; l < 3; ++l) {
                jet.psi[l][p] += b * psi[l];
                for (int j = 0; j < 3; ++j) jet.grad[l][j][p] += db[j] * psi[l] + b * grad[l][j];
                if (!second) continue;
                for (int j = 0; j < 3; ++j)
                    for (int k = j; k < 3; ++k) {
                        const int h = hessianIndex(j, k);
                        jet.hess[l][h][p] += B.hess[h][q] * psi[l] + db[j] * grad[l][k] + db[k] * grad[l][j] +
                                             b * (j == k ? -w[l] : T(0));
                    }
            }
        }
    }
    return any;
}

template <class T>
void WindField::evaluateJet(double time, const PositionBlock<T>& block, JetOrder order, const ObstaclesAt& at,
                            PotentialJetBlock<T>& jet) const
{
    evaluateFreeJet(time, block, order, jet);
    if (mObstacles.empty()) return;
    const std::size_t n = block.count;
    ScalarJetBlock<T> mask, factor;
    subtractGauge(jet, block, at.expansions, order);
    if (!at.solids.empty()) {
        mask.setOne(n);
        for (const Obstacle& o : at.solids) {
            o.ramp(block, order, factor);
            multiplyScalarJet(mask, factor, n, order);
        }
        multiplyJet(jet, mask, order);
    }
    addRigidMotion(at, block, order, jet);
    if (mGround) {
        // Below the ground the images' mirror field would go on: the air there is the solid's.
        const T h = T(mGround->height);
        for (std::size_t p = 0; p < n; ++p) {
            if (block.z[p] >= h) continue;
            for (int l = 0; l < 3; ++l) {
                jet.psi[l][p] = T(0);
                for (int j = 0; j < 3; ++j) jet.grad[l][j][p] = T(0);
                if (order == JetOrder::Second)
                    for (int k = 0; k < 6; ++k) jet.hess[l][k][p] = T(0);
            }
        }
    }
}

void WindField::sampleVelocity(double time, Vec3Span<const float> x, Vec3Span<float> u, const ObstaclesAt& at) const
{
    // The unbounded uniform flows summed about the first one's origin o:
    //   Σ ½ w_k U_k × (x − o_k) = H × (x − o) + Σ ½ w_k U_k × (o − o_k).
    // Over the ground they are (z − h) Σ w_k U_k × ẑ (uniform_flow.h).
    Vec3d half{0.0, 0.0, 0.0}, origin{0.0, 0.0, 0.0}, offset{0.0, 0.0, 0.0}, groundWind{0.0, 0.0, 0.0};
    bool first = true;
    for (const std::vector<WindTerm>* list : {&mWalled, &mRamped}) {
        for (const WindTerm& t : *list) {
            const auto* uniform = std::get_if<UniformFlow>(&t.primitive);
            if (!uniform || t.bounds) continue;
            const double w = t.window.weight(time);
            if (w == 0.0) continue;
            if (uniform->onGround()) {
                groundWind = groundWind + w * uniform->velocityAt(time);
                continue;
            }
            if (first) origin = uniform->gaugeOrigin(), first = false;
            const Vec3d h = (0.5 * w) * uniform->velocityAt(time);
            half = half + h;
            offset = offset + cross(h, origin - uniform->gaugeOrigin());
        }
    }
    PotentialJetBlock<float> jet, ramped;
    const bool hasRamped = mGround && !mRamped.empty();
    GroundStage ground{false, 0.0f, 0.0f, {}, {}};
    if (hasRamped) {
        ground = {true, float(mGround->height), float(1.0 / mGround->ramp), {}, {}};
        for (int l = 0; l < 3; ++l) {
            ground.psi[l] = ramped.psi[l];
            for (int j = 0; j < 3; ++j) ground.grad[l][j] = ramped.grad[l][j];
        }
    } else if (mGround) {
        // Nothing for the ground to ramp: only its floor (zero wind below it). A ramp over
        // zeros adds nothing.
        ground = {true, float(mGround->height), float(1.0 / mGround->ramp), {}, {}};
        ramped.clear(kJetBlock, JetOrder::First);
        for (int l = 0; l < 3; ++l) {
            ground.psi[l] = ramped.psi[l];
            for (int j = 0; j < 3; ++j) ground.grad[l][j] = ramped.grad[l][j];
        }
    }
    FirstFinish finish{
        {float(half.x), float(half.y), float(half.z)},
        {float(origin.x), float(origin.y), float(origin.z)},
        {float(offset.x), float(offset.y), float(offset.z)},
        {float(groundWind.x), float(groundWind.y)},
        ground,
        {at.kernels.data(), at.kernels.size(), at.obstacleKernels.data(), at.obstacleKernels.size(), {}}};
    // The rigid motions in the kernel when every solid is one of its analytic obstacles (then
    // obstacleKernels[k] is solids[k]); else by the scalar code after it.
    std::vector<RigidKernel> rigidKernels;
    const bool rigidInKernel =
        !at.rigid.empty() && at.rampedApart.empty() && at.obstacleKernels.size() <= kRigidStageObstacles;
    if (rigidInKernel) {
        for (const RigidMotion& m : at.rigid) {
            rigidKernels.push_back({static_cast<std::uint32_t>(m.solid),
                                    {float(m.origin.x), float(m.origin.y), float(m.origin.z)},
                                    {float(m.velocity.x), float(m.velocity.y), float(m.velocity.z)},
                                    {float(m.spin.x), float(m.spin.y), float(m.spin.z)}});
        }
        finish.obstacles.rigid = rigidKernels.data();
        finish.obstacles.rigidCount = rigidKernels.size();
    }
    const SimdKernels& kernels = simdKernels();
    ScalarJetBlock<float> mask, factor;
    PotentialJetBlock<float> rigid;
    float rigidWind[3][kJetBlock];
    for (std::size_t begin = 0; begin < x.size; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, x.size - begin);
        const PositionBlock<float> block{x.x + begin, x.y + begin, x.z + begin, n};
        evaluateFreeJet(time, block, JetOrder::First, jet, hasRamped ? &ramped : nullptr, true, false);
        if (!at.rampedApart.empty()) {
            // The level sets' and turned boxes' ramps (obstacles.h), multiplied in by the kernel.
            mask.setOne(n);
            for (std::size_t k : at.rampedApart) {
                at.solids[k].ramp(block, JetOrder::First, factor);
                multiplyScalarJet(mask, factor, n, JetOrder::First);
            }
            finish.obstacles.extraFactor[0] = mask.value;
            for (int a = 0; a < 3; ++a) finish.obstacles.extraFactor[1 + a] = mask.grad[a];
        }
        float* const velocity[3] = {u.x + begin, u.y + begin, u.z + begin};
        kernels.finishFirst(finish, firstJetBlock(block, jet), velocity);
        if (!at.rigid.empty() && !rigidInKernel) {
            // The moving solids' rigid motion, near them only (addRigidMotion), by its own curl.
            rigid.clear(n, JetOrder::First);
            if (addRigidMotion(at, block, JetOrder::First, rigid)) {
                curlOfJet(rigid, Vec3Span<float>{rigidWind[0], rigidWind[1], rigidWind[2], n},
                          static_cast<float* const*>(nullptr));
                for (std::size_t p = 0; p < n; ++p) {
                    if (mGround && block.z[p] < float(mGround->height)) continue;  // the kernel's floor
                    for (int a = 0; a < 3; ++a) velocity[a][p] += rigidWind[a][p];
                }
            }
        }
        // Zeros with one sign: a still point's −0 became +0 only in the blocks where the rigid
        // motion was added, so its bits depended on its neighbours. With every zero +0, each point
        // gets the same bits in any batch (SmokeVelocity.EveryPresetsWindGivesEachPointTheSameBitsInAnyBatch),
        // which is what lets the frame's writer find a smoke particle's v again from its position.
        for (int a = 0; a < 3; ++a)
            for (std::size_t p = 0; p < n; ++p) velocity[a][p] += 0.0f;
    }
}

template <class T>
void WindField::sample(double time, Vec3Span<const T> x, Vec3Span<T> u, T* const* jacobian) const
{
    const JetOrder order = jacobian ? JetOrder::Second : JetOrder::First;
    const std::shared_ptr<const ObstaclesAt> gauge = obstaclesAt(time);
    if constexpr (std::is_same_v<T, float>) {
        if (!jacobian) return sampleVelocity(time, x, u, *gauge);
    }
    PotentialJetBlock<T> jet;
    for (std::size_t begin = 0; begin < x.size; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, x.size - begin);
        evaluateJet(time, PositionBlock<T>{x.x + begin, x.y + begin, x.z + begin, n}, order, *gauge, jet);
        T* blockJacobian[9];
        if (jacobian) {
            for (int e = 0; e < 9; ++e) blockJacobian[e] = jacobian[e] + begin;
        }
        curlOfJet(jet, u.subspan(begin, n), jacobian ? blockJacobian : nullptr);
    }
}

template void WindField::sample<float>(double, Vec3Span<const float>, Vec3Span<float>, float* const*) const;
template void WindField::sample<double>(double, Vec3Span<const double>, Vec3Span<double>, double* const*) const;

WindSample WindField::sampleAt(const Vec3d& x, double time) const
{
    double u[3], j[9];
    double* jacobian[9];
    for (int e = 0; e < 9; ++e) jacobian[e] = &j[e];
    sample<double>(time, Vec3Span<const double>{&x.x, &x.y, &x.z, 1}, Vec3Span<double>{&u[0], &u[1], &u[2], 1},
                   jacobian);
    WindSample s;
    s.velocity = {u[0], u[1], u[2]};
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) s.jacobian(i, k) = j[3 * i + k];
    return s;
}

Vec3d WindField::potentialAt(const Vec3d& x, double time) const
{
    PotentialJetBlock<double> jet;
    evaluateJet(time, PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, *obstaclesAt(time), jet);
    return {jet.psi[0][0], jet.psi[1][0], jet.psi[2][0]};
}

double WindField::smallestFeature() const
{
    double smallest = std::numeric_limits<double>::infinity();
    for (const WindTerm& t : mTerms) {
        std::visit(
            [&](const auto& p) {
                using P = std::decay_t<decltype(p)>;
                if constexpr (std::is_same_v<P, CurlNoise>) {
                    const CurlNoiseDef& d = p.def();
                    const double finest = d.featureSize / std::pow(d.lacunarity, d.octaves - 1);
                    smallest = std::min(smallest, finest * std::min({d.scale.x, d.scale.y, d.scale.z}));
                } else if constexpr (std::is_same_v<P, LineVortex> || std::is_same_v<P, VortexRing> ||
                                     std::is_same_v<P, DustDevil>) {
                    smallest = std::min(smallest, p.def().coreRadius);
                }
            },
            t.primitive);
        if (t.bounds) smallest = std::min(smallest, t.bounds->def().falloff);
    }
    for (const Obstacle& o : mObstacles) {
        smallest = std::min(smallest, o.rampDistance());
        // The flow bends round the solid's own shape too: its radius, its box's edges.
        Vec3d centre, half;
        if (obstacleBox(o, centre, half)) smallest = std::min({smallest, half.x, half.y, half.z});
    }
    return smallest;
}

std::string WindField::describe() const
{
    std::ostringstream os;
    os << "wind of " << mTerms.size() << " primitive(s) and " << mObstacles.size() << " obstacle(s)";
    for (const WindTerm& t : mTerms) {
        os << "\n  " << std::visit([](const auto& q) { return q.describe(); }, t.primitive);
        if (!t.window.isAlways()) os << ", " << t.window.describe();
        if (t.bounds) os << ", " << t.bounds->describe();
    }
    for (const Obstacle& o : mObstacles) os << "\n  " << o.describe();
    return os.str();
}

WindField parseWindField(const PresetTable& wind, const std::string& presetDirectory, double fps)
{
    std::vector<WindTerm> terms;
    auto add = [&](std::string_view key, auto parsePrimitive) {
        for (const PresetTable& t : wind.tableArray(key)) {
            const TimeWindow window = parseTimeWindow(t);
            std::optional<RegionMask> bounds;
            if (auto b = t.table("bounds")) bounds = parseRegionMask(*b);
            terms.push_back(WindTerm{parsePrimitive(t), window, bounds});
        }
    };
    add("uniform", [](const PresetTable& t) { return WindPrimitive(UniformFlow(parseUniformFlowDef(t))); });
    add("curl_noise", [](const PresetTable& t) { return WindPrimitive(CurlNoise(parseCurlNoiseDef(t))); });
    add("vortex", [](const PresetTable& t) { return WindPrimitive(LineVortex(parseLineVortexDef(t))); });
    add("vortex_ring", [](const PresetTable& t) { return WindPrimitive(VortexRing(parseVortexRingDef(t))); });
    add("dust_devil", [](const PresetTable& t) { return WindPrimitive(DustDevil(parseDustDevilDef(t))); });
    std::vector<Obstacle> obstacles;
    bool ground = false;
    for (const PresetTable& t : wind.tableArray("obstacle")) {
        obstacles.push_back(parseObstacle(t, presetDirectory, fps));
        if (std::holds_alternative<GroundObstacle>(obstacles.back().shape)) {
            if (ground) t.fail("shape", "a wind has at most one ground plane");
            ground = true;
        }
    }
    wind.finish();
    return WindField(std::move(terms), std::move(obstacles));
}

}  // namespace windfx
