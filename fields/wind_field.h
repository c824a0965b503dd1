#pragma once
// The wind: a sum of vector-potential primitives, u(x,t) = ∇×Σψ_k(x,t), evaluated for a batch
// of points at one time. The primitive set is closed (a std::variant), dispatched once per
// block of points rather than once per point.
//
// Preset table [wind] holds arrays of primitive tables:
//   [[wind.uniform]]      uniform flow          (fields/uniform_flow.h)
//   [[wind.curl_noise]]   curl noise            (fields/curl_noise.h)
// With no primitive at all the air is still (u = 0).
#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "core/vec3.h"
#include "fields/curl_noise.h"
#include "fields/uniform_flow.h"

namespace windfx {

class PresetTable;

using WindPrimitive = std::variant<UniformFlow, CurlNoise>;

/// The velocity and its Jacobian J(i,k) = ∂u_i/∂x_k at one point.
struct WindSample {
    Eigen::Vector3d velocity;
    Eigen::Matrix3d jacobian;
};

class WindField {
public:
    WindField() = default;
    explicit WindField(std::vector<WindPrimitive> primitives) : mPrimitives(std::move(primitives)) {}

    /// u(x, t) for every point of `x`, written to `u`. When `jacobian` is non-null it holds nine
    /// arrays, jacobian[3i+k][p] = ∂u_i/∂x_k at point p. Instantiated for float and double.
    template <class T>
    void sample(double time, Vec3Span<const T> x, Vec3Span<T> u, T* const* jacobian = nullptr) const;

    /// One point in double precision: for verification, tests and tools, not for hot loops.
    WindSample sampleAt(const Vec3d& x, double time) const;

    const std::vector<WindPrimitive>& primitives() const { return mPrimitives; }
    std::string describe() const;

private:
    std::vector<WindPrimitive> mPrimitives;
};

/// Builds the wind from a preset's [wind] table; throws InputError on a bad key or value.
WindField parseWindField(const PresetTable& wind);

}  // namespace windfx
