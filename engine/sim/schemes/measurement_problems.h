#pragma once
// The notes' three test equations in one linear model, a(x, v) = g − K x − D v:
// constant acceleration (K = D = 0), position dependence (a spring, g = D = 0), velocity
// dependence (damping, g = K = 0), and the damped spring. Exact solutions are in
// scheme_measurement.cpp. Used to measure the schemes, never by particle kinds.
#include <cstddef>

#include "core/vec3.h"
#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/motion_chunk.h"

namespace windfx {

struct LinearTestEquation {
    bool linearInVelocity() const { return true; }
    Vec3d g{};       // m/s²
    double K = 0.0;  // 1/s²
    double D = 0.0;  // 1/s

    template <class T>
    void accelerate(double, std::size_t, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                    AccelerationJacobians<T> jacobians) const
    {
        const T k = static_cast<T>(K), d = static_cast<T>(D);
        for (std::size_t i = 0; i < x.size; ++i) {
            a.x[i] = T(g.x) - k * x.x[i] - d * v.x[i];
            a.y[i] = T(g.y) - k * x.y[i] - d * v.y[i];
            a.z[i] = T(g.z) - k * x.z[i] - d * v.z[i];
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    if (jacobians.position) jacobians.position[3 * r + c][i] = r == c ? -k : T(0);
                    if (jacobians.velocity) jacobians.velocity[3 * r + c][i] = r == c ? -d : T(0);
                }
            }
        }
    }
};

/// One particle in double precision, for the measurements and tests: its state as a chunk of one.
struct SingleParticle {
    double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, drift = 0.0;
    MotionChunk<double> chunk() { return {{&x[0], &x[1], &x[2], 1}, {&v[0], &v[1], &v[2], 1}, &drift, 0}; }
};

}  // namespace windfx
