#include "core/motion_track.h"

#include <cmath>
#include <numbers>

#include "core/preset_table.h"

namespace windfx {

namespace {

struct Quad {
    double c[4];
    Quad operator+(const Quad& o) const { return {{c[0] + o.c[0], c[1] + o.c[1], c[2] + o.c[2], c[3] + o.c[3]}}; }
    Quad operator-(const Quad& o) const { return {{c[0] - o.c[0], c[1] - o.c[1], c[2] - o.c[2], c[3] - o.c[3]}}; }
    friend Quad operator*(double s, const Quad& q) { return {{s * q.c[0], s * q.c[1], s * q.c[2], s * q.c[3]}}; }
    double dot(const Quad& o) const { return c[0] * o.c[0] + c[1] * o.c[1] + c[2] * o.c[2] + c[3] * o.c[3]; }
};

// The cubic Hermite spline through (times[i], values[i]) with Catmull–Rom tangents inside and
// zero tangents at both ends, held outside: its value and time derivative at t. `times(i)` and
// `values(i)` read key i of n (no copy of the keys: a moving emitter asks for every birth).
template <class V, class Times, class Values>
void hermite(const Times& times, const Values& values, std::size_t n, double t, V& value, V& rate)
{
    rate = 0.0 * values(0);
    if (n == 1 || t <= times(0)) {
        value = values(0);
        return;
    }
    if (t >= times(n - 1)) {
        value = values(n - 1);
        return;
    }
    std::size_t i = 0;
    while (t >= times(i + 1)) ++i;
    auto tangent = [&](std::size_t k) {
        if (k == 0 || k == n - 1) return 0.0 * values(0);
        return (1.0 / (times(k + 1) - times(k - 1))) * (values(k + 1) - values(k - 1));
    };
    const double h = times(i + 1) - times(i), s = (t - times(i)) / h, s2 = s * s, s3 = s2 * s;
    const V m0 = h * tangent(i), m1 = h * tangent(i + 1);
    value = (2 * s3 - 3 * s2 + 1) * values(i) + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * values(i + 1) +
            (s3 - s2) * m1;
    rate = (1.0 / h) * ((6 * s2 - 6 * s) * values(i) + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * values(i + 1) +
                        (3 * s2 - 2 * s) * m1);
}

}  // namespace

MotionTrack::MotionTrack(const Vec3d& restCentre, std::vector<CentreKey> centres, std::vector<RotationKey> rotations)
    : mRestCentre(restCentre), mCentres(std::move(centres)), mRotations(std::move(rotations))
{
    for (const RotationKey& k : mRotations) {
        const double half = 0.5 * k.degrees * std::numbers::pi / 180.0;
        const Vec3d a = (1.0 / length(k.axis)) * k.axis;
        Quaternion q{std::cos(half), std::sin(half) * a.x, std::sin(half) * a.y, std::sin(half) * a.z};
        if (!mQuaternions.empty()) {
            const Quaternion& p = mQuaternions.back();
            if (p.w * q.w + p.x * q.x + p.y * q.y + p.z * q.z < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
        }
        mQuaternions.push_back(q);
    }
}

double MotionTrack::firstKey() const
{
    double t = mCentres.empty() ? (mRotations.empty() ? 0.0 : mRotations.front().time) : mCentres.front().time;
    if (!mRotations.empty()) t = std::min(t, mRotations.front().time);
    return t;
}

double MotionTrack::lastKey() const
{
    double t = mCentres.empty() ? (mRotations.empty() ? 0.0 : mRotations.back().time) : mCentres.back().time;
    if (!mRotations.empty()) t = std::max(t, mRotations.back().time);
    return t;
}

RigidState MotionTrack::at(double time) const
{
    RigidState s{mRestCentre, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    if (!mCentres.empty()) {
        hermite([&](std::size_t i) { return mCentres[i].time; }, [&](std::size_t i) { return mCentres[i].centre; },
                mCentres.size(), time, s.centre, s.velocity);
    }
    if (!mQuaternions.empty()) {
        Quad h, dh;
        hermite([&](std::size_t i) { return mRotations[i].time; },
                [&](std::size_t i) {
                    const Quaternion& q = mQuaternions[i];
                    return Quad{{q.w, q.x, q.y, q.z}};
                },
                mQuaternions.size(), time, h, dh);
        // q = h/|h|, q̇ = (ḣ − q (q·ḣ))/|h|; the spin ω = 2 vec(q̇ q*) = 2 (w v̇ − ẇ v + v × v̇).
        const double norm = std::sqrt(h.dot(h));
        const Quad q = (1.0 / norm) * h;
        const Quad dq = (1.0 / norm) * (dh - q.dot(dh) * q);
        const double w = q.c[0], x = q.c[1], y = q.c[2], z = q.c[3];
        const Vec3d v{x, y, z}, dv{dq.c[1], dq.c[2], dq.c[3]};
        s.spin = 2.0 * (w * dv - dq.c[0] * v + cross(v, dv));
        s.R[0][0] = 1 - 2 * (y * y + z * z), s.R[0][1] = 2 * (x * y - w * z), s.R[0][2] = 2 * (x * z + w * y);
        s.R[1][0] = 2 * (x * y + w * z), s.R[1][1] = 1 - 2 * (x * x + z * z), s.R[1][2] = 2 * (y * z - w * x);
        s.R[2][0] = 2 * (x * z - w * y), s.R[2][1] = 2 * (y * z + w * x), s.R[2][2] = 1 - 2 * (x * x + y * y);
    }
    return s;
}

MotionTrack parseMotionTrack(const PresetTable& table, const Vec3d& restCentre)
{
    std::vector<MotionTrack::CentreKey> centres;
    for (const PresetTable::VectorKey& k : table.vectorKeys("center_keys", false, Range::between(-1e6, 1e6)))
        centres.push_back({k.time, k.vector});
    std::vector<MotionTrack::RotationKey> rotations;
    const auto keys = table.vectorKeys("rotation_keys", true, Range::between(-1e6, 1e6), Range::between(-1e6, 1e6));
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (!(length(keys[i].vector) > 1e-12)) {
            table.fail("rotation_keys", "element " + std::to_string(i) + ": the axis must not be the zero vector");
        }
        rotations.push_back({keys[i].time, keys[i].vector, keys[i].scalar});
    }
    return MotionTrack(restCentre, std::move(centres), std::move(rotations));
}

}  // namespace windfx
