#pragma once
// A plain 3-vector for definitions and per-point math. Hot loops work on structure-of-arrays
// spans instead (see Vec3Span); this type is for the few values a loop body holds at once.
#include <cmath>
#include <cstddef>
#include <ostream>

namespace windfx {

template <class T>
struct Vec3 {
    T x{}, y{}, z{};

    constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr const T& operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    friend constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
    friend constexpr Vec3 operator*(T s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
    friend constexpr bool operator==(Vec3 a, Vec3 b) = default;
    friend std::ostream& operator<<(std::ostream& os, Vec3 a)
    {
        return os << '(' << a.x << ", " << a.y << ", " << a.z << ')';
    }
};

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;

template <class T>
constexpr T dot(Vec3<T> a, Vec3<T> b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

template <class T>
constexpr Vec3<T> cross(Vec3<T> a, Vec3<T> b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class T>
T length(Vec3<T> a)
{
    return std::sqrt(dot(a, a));
}

/// Three parallel arrays of one length: the structure-of-arrays form of n points or vectors.
template <class T>
struct Vec3Span {
    T* x = nullptr;
    T* y = nullptr;
    T* z = nullptr;
    std::size_t size = 0;

    Vec3Span subspan(std::size_t offset, std::size_t count) const
    {
        return {x + offset, y + offset, z + offset, count};
    }
    operator Vec3Span<const T>() const { return {x, y, z, size}; }
};

}  // namespace windfx
