#include "fields/wind_field.h"

#include <algorithm>
#include <sstream>

#include "core/preset_table.h"

namespace windfx {

template <class T>
void WindField::sample(double time, Vec3Span<const T> x, Vec3Span<T> u, T* const* jacobian) const
{
    PotentialJetBlock<T> jet;
    const JetOrder order = jacobian ? JetOrder::Second : JetOrder::First;
    for (std::size_t begin = 0; begin < x.size; begin += kJetBlock) {
        const std::size_t n = std::min(kJetBlock, x.size - begin);
        const PositionBlock<T> block{x.x + begin, x.y + begin, x.z + begin, n};
        jet.clear(n, order);
        for (const WindPrimitive& primitive : mPrimitives) {
            std::visit(
                [&](const auto& p) {
                    if (order == JetOrder::Second) {
                        p.template accumulate<JetOrder::Second>(block, time, jet);
                    } else {
                        p.template accumulate<JetOrder::First>(block, time, jet);
                    }
                },
                primitive);
        }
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

std::string WindField::describe() const
{
    std::ostringstream os;
    os << "wind of " << mPrimitives.size() << " primitive(s)";
    for (const WindPrimitive& p : mPrimitives) {
        os << "\n  " << std::visit([](const auto& q) { return q.describe(); }, p);
    }
    return os.str();
}

WindField parseWindField(const PresetTable& wind)
{
    std::vector<WindPrimitive> primitives;
    for (const PresetTable& t : wind.tableArray("uniform")) primitives.emplace_back(UniformFlow(parseUniformFlowDef(t)));
    for (const PresetTable& t : wind.tableArray("curl_noise")) primitives.emplace_back(CurlNoise(parseCurlNoiseDef(t)));
    wind.finish();
    return WindField(std::move(primitives));
}

}  // namespace windfx
