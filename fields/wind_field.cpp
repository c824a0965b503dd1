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
    chooseGauges();
}

WindField::WindField(std::vector<WindTerm> terms, std::vector<Obstacle> obstacles)
    : mTerms(std::move(terms)), mObstacles(std::move(obstacles))
{
    chooseGauges();
}

// The uniform flows' potentials ψ = ½ U × (x − o) have o on the ground plane when there is one
// (the breeze then has a boundary layer over it: the ground is not re-centred); a bounded
// uniform flow is referenced to its region's centre. Near obstacles the gauge field of
// obstacle_gauge.h re-centres the whole summed potential, these included.
void WindField::chooseGauges()
{
    bool hasGround = false;
    double groundHeight = 0.0, groundInfluence = 0.0;
    for (const Obstacle& o : mObstacles) {
        if (const auto* g = std::get_if<GroundObstacle>(&o.shape); g && !hasGround) {
            hasGround = true;
            groundHeight = g->height;
            groundInfluence = o.influence;
        }
    }
    mGaugeCentres = gaugeCentres(mObstacles, hasGround, groundHeight, groundInfluence);
    mObstacleKernels.clear();
    mLevelSets.clear();
    for (std::size_t i = 0; i < mObstacles.size(); ++i) {
        if (const std::optional<ObstacleKernel> k = obstacleKernel(mObstacles[i])) {
            mObstacleKernels.push_back(*k);
        } else {
            mLevelSets.push_back(i);
        }
    }
    Vec3d meanWind{0.0, 0.0, 0.0};
    for (WindTerm& term : mTerms) {
        if (auto* uniform = std::get_if<UniformFlow>(&term.primitive)) {
            uniform->setGaugeOrigin(term.bounds ? term.bounds->def().center : Vec3d{0.0, 0.0, groundHeight});
            meanWind = meanWind + uniform->def().velocity;
        }
    }
    for (WindTerm& term : mTerms) {
        if (auto* noise = std::get_if<CurlNoise>(&term.primitive)) noise->setMeanWind(meanWind);
    }
}

template <class T>
void WindField::evaluateFreeJet(double time, const PositionBlock<T>& block, JetOrder order, PotentialJetBlock<T>& jet,
                                bool withNoise, bool withUnboundedUniform) const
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
    jet.clear(n, order);
    for (const WindTerm& t : mTerms) {
        const double w = t.window.weight(time);
        if (w == 0.0 || (!withNoise && std::holds_alternative<CurlNoise>(t.primitive))) continue;
        if (!withUnboundedUniform && !t.bounds && std::holds_alternative<UniformFlow>(t.primitive)) continue;
        if (w == 1.0 && !t.bounds) {
            accumulate(t.primitive, jet);
            continue;
        }
        term.clear(n, order);
        accumulate(t.primitive, term);
        if (t.bounds) {
            t.bounds->evaluate(block, order, mask);
            multiplyJet(term, mask, order);
        }
        addScaledJet(jet, term, T(w), order);
    }
}

std::shared_ptr<const WindField::GaugeFits> WindField::gaugeAt(double time) const
{
    static const auto none = std::make_shared<const GaugeFits>();
    if (mGaugeCentres.empty()) return none;
    GaugeCache& cache = mGaugeCache;
    {
        std::lock_guard<std::mutex> lock(cache.mutex);
        for (std::size_t i = 0; i < GaugeCache::kEntries; ++i)
            if (cache.fits[i] && cache.times[i] == time) return cache.fits[i];
    }
    auto fits = std::make_shared<const GaugeFits>(fitGauges(time));
    std::lock_guard<std::mutex> lock(cache.mutex);
    cache.times[cache.next] = time;
    cache.fits[cache.next] = fits;
    cache.next = (cache.next + 1) % GaugeCache::kEntries;
    return fits;
}

WindField::GaugeFits WindField::fitGauges(double time) const
{
    GaugeFits fits;
    std::vector<GaugeExpansion>& gauge = fits.expansions;
    if (mGaugeCentres.empty()) return fits;
    gauge.reserve(mGaugeCentres.size());
    // Every centre's fit points in one list, evaluated a block at a time.
    const std::size_t total = mGaugeCentres.size() * kGaugeFitPoints;
    std::vector<double> x(total), y(total), z(total);
    for (std::size_t i = 0; i < total; ++i) {
        const Vec3d p = mGaugeCentres[i / kGaugeFitPoints].fitPoint(static_cast<int>(i % kGaugeFitPoints));
        x[i] = p.x, y[i] = p.y, z[i] = p.z;
    }
    std::vector<Vec3d> psi(total);
    PotentialJetBlock<double> jet;
    for (std::size_t begin = 0; begin < total; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, total - begin);
        evaluateFreeJet(time, PositionBlock<double>{&x[begin], &y[begin], &z[begin], n}, JetOrder::First, jet, false);
        for (std::size_t i = 0; i < n; ++i) psi[begin + i] = {jet.psi[0][i], jet.psi[1][i], jet.psi[2][i]};
    }
    for (std::size_t c = 0; c < mGaugeCentres.size(); ++c)
        gauge.push_back(fitGauge(mGaugeCentres[c], &psi[c * kGaugeFitPoints]));
    for (const GaugeExpansion& e : gauge) fits.kernels.push_back(gaugeKernel(e));
    return fits;
}

template <class T>
void WindField::evaluateJet(double time, const PositionBlock<T>& block, JetOrder order, const GaugeFits& gauge,
                            PotentialJetBlock<T>& jet) const
{
    evaluateFreeJet(time, block, order, jet);
    if (mObstacles.empty()) return;
    const std::size_t n = block.count;
    ScalarJetBlock<T> mask, factor;
    subtractGauge(jet, block, gauge.expansions, order);
    mask.setOne(n);
    for (const Obstacle& o : mObstacles) {
        o.ramp(block, order, factor);
        multiplyScalarJet(mask, factor, n, order);
    }
    multiplyJet(jet, mask, order);
}

void WindField::sampleVelocity(double time, Vec3Span<const float> x, Vec3Span<float> u, const GaugeFits& gauge) const
{
    // The unbounded uniform flows summed about the first one's origin o:
    //   Σ ½ w_k U_k × (x − o_k) = H × (x − o) + Σ ½ w_k U_k × (o − o_k).
    Vec3d half{0.0, 0.0, 0.0}, origin{0.0, 0.0, 0.0}, offset{0.0, 0.0, 0.0};
    bool first = true;
    for (const WindTerm& t : mTerms) {
        const auto* uniform = std::get_if<UniformFlow>(&t.primitive);
        if (!uniform || t.bounds) continue;
        const double w = t.window.weight(time);
        if (w == 0.0) continue;
        if (first) origin = uniform->gaugeOrigin(), first = false;
        const Vec3d h = (0.5 * w) * uniform->velocityAt(time);
        half = half + h;
        offset = offset + cross(h, origin - uniform->gaugeOrigin());
    }
    FirstFinish finish{
        {float(half.x), float(half.y), float(half.z)},
        {float(origin.x), float(origin.y), float(origin.z)},
        {float(offset.x), float(offset.y), float(offset.z)},
        {gauge.kernels.data(), gauge.kernels.size(), mObstacleKernels.data(), mObstacleKernels.size(), {}}};
    const SimdKernels& kernels = simdKernels();
    PotentialJetBlock<float> jet;
    ScalarJetBlock<float> mask, factor;
    for (std::size_t begin = 0; begin < x.size; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, x.size - begin);
        const PositionBlock<float> block{x.x + begin, x.y + begin, x.z + begin, n};
        evaluateFreeJet(time, block, JetOrder::First, jet, true, false);
        if (!mLevelSets.empty()) {
            // The level sets' ramps (fields/level_set_obstacle.cpp), multiplied in by the kernel.
            mask.setOne(n);
            for (std::size_t i : mLevelSets) {
                mObstacles[i].ramp(block, JetOrder::First, factor);
                multiplyScalarJet(mask, factor, n, JetOrder::First);
            }
            finish.obstacles.extraFactor[0] = mask.value;
            for (int a = 0; a < 3; ++a) finish.obstacles.extraFactor[1 + a] = mask.grad[a];
        }
        float* const velocity[3] = {u.x + begin, u.y + begin, u.z + begin};
        kernels.finishFirst(finish, firstJetBlock(block, jet), velocity);
    }
}

template <class T>
void WindField::sample(double time, Vec3Span<const T> x, Vec3Span<T> u, T* const* jacobian) const
{
    const JetOrder order = jacobian ? JetOrder::Second : JetOrder::First;
    const std::shared_ptr<const GaugeFits> gauge = gaugeAt(time);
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
    evaluateJet(time, PositionBlock<double>{&x.x, &x.y, &x.z, 1}, JetOrder::First, *gaugeAt(time), jet);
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
    for (const Obstacle& o : mObstacles) smallest = std::min(smallest, o.influence);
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

WindField parseWindField(const PresetTable& wind, const std::string& presetDirectory)
{
    std::vector<WindTerm> terms;
    auto add = [&](std::string_view key, auto parsePrimitive) {
        for (const PresetTable& t : wind.tableArray(key)) {
            const TimeWindow window = parseTimeWindow(t);
            std::optional<RegionMask> bounds;
            if (auto b = t.table("bounds")) bounds = RegionMask(parseRegionMaskDef(*b));
            terms.push_back(WindTerm{parsePrimitive(t), window, bounds});
        }
    };
    add("uniform", [](const PresetTable& t) { return WindPrimitive(UniformFlow(parseUniformFlowDef(t))); });
    add("curl_noise", [](const PresetTable& t) { return WindPrimitive(CurlNoise(parseCurlNoiseDef(t))); });
    add("vortex", [](const PresetTable& t) { return WindPrimitive(LineVortex(parseLineVortexDef(t))); });
    add("vortex_ring", [](const PresetTable& t) { return WindPrimitive(VortexRing(parseVortexRingDef(t))); });
    add("dust_devil", [](const PresetTable& t) { return WindPrimitive(DustDevil(parseDustDevilDef(t))); });
    std::vector<Obstacle> obstacles;
    for (const PresetTable& t : wind.tableArray("obstacle")) obstacles.push_back(parseObstacle(t, presetDirectory));
    wind.finish();
    return WindField(std::move(terms), std::move(obstacles));
}

}  // namespace windfx
