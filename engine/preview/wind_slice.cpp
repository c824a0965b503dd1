#include "engine/preview/wind_slice.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace windfx {

namespace {

int axisIndex(char c) { return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1; }

// A dark-blue → teal → yellow ramp (close to viridis), by linear interpolation of five stops.
void speedColour(double t, std::uint8_t rgb[3])
{
    static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    t = std::clamp(t, 0.0, 1.0) * 4.0;
    const int i = std::min(3, static_cast<int>(t));
    const double f = t - i;
    for (int c = 0; c < 3; ++c) rgb[c] = static_cast<std::uint8_t>(stops[i][c] + f * (stops[i + 1][c] - stops[i][c]));
}

bool insideObstacle(const std::vector<Obstacle>& obstacles, const Vec3d& x)
{
    for (const Obstacle& o : obstacles) {
        if (o.distanceAt(x).distance < 0.0) return true;
    }
    return false;
}

}  // namespace

WindSlice renderWindSlice(const WindField& wind, const WindSliceOptions& o)
{
    const int a = axisIndex(o.plane[0]), b = axisIndex(o.plane[1]);
    if (a < 0 || b < 0 || a == b)
        throw InputError(std::string("unknown slice plane \"") + o.plane + "\" (use xy, xz or yz)");
    const int c = 3 - a - b;
    const double ea = o.max[a] - o.min[a], eb = o.max[b] - o.min[b];
    const int width = std::max(16, o.width);
    const int height = std::max(16, static_cast<int>(std::lround(width * eb / ea)));
    const double pixel = ea / width;
    auto world = [&](double px, double py) {
        Vec3d x;
        x[a] = o.min[a] + (px + 0.5) * pixel;
        x[b] = o.max[b] - (py + 0.5) * pixel;  // image rows go down, the axis goes up
        x[c] = o.at;
        return x;
    };

    // Speed at every pixel, in one batch.
    const std::size_t n = static_cast<std::size_t>(width) * height;
    std::vector<float> px(n), py(n), pz(n), u(n), v(n), w(n);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const Vec3d p = world(x, y);
            const std::size_t i = static_cast<std::size_t>(y) * width + x;
            px[i] = float(p.x), py[i] = float(p.y), pz[i] = float(p.z);
        }
    wind.sample<float>(o.time, Vec3Span<const float>{px.data(), py.data(), pz.data(), n},
                       Vec3Span<float>{u.data(), v.data(), w.data(), n});
    std::vector<double> speed(n);
    for (std::size_t i = 0; i < n; ++i)
        speed[i] = std::sqrt(double(u[i]) * u[i] + double(v[i]) * v[i] + double(w[i]) * w[i]);
    std::vector<double> sorted = speed;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(0.98 * (n - 1)), sorted.end());
    const double maxSpeed = std::max(1e-9, sorted[static_cast<std::size_t>(0.98 * (n - 1))]);

    const std::vector<Obstacle> obstacles = wind.posedObstacles(o.time);
    WindSlice slice{IndexedImage(width, height), maxSpeed};
    IndexedImage& image = slice.image;
    for (int i = 0; i < 200; ++i) {
        std::uint8_t rgb[3];
        speedColour(i / 199.0, rgb);
        image.setColour(i, rgb[0], rgb[1], rgb[2]);
    }
    image.setColour(200, 90, 90, 90);
    image.setColour(201, 235, 235, 235);
    image.setColour(202, 20, 20, 20);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * width + x;
            image.at(x, y) = insideObstacle(obstacles, world(x, y))
                                 ? 200
                                 : static_cast<std::uint8_t>(std::min(199.0, 199.0 * speed[i] / maxSpeed));
        }

    // Streamlines of the in-plane flow from a grid of seeds, traced both ways with midpoint
    // steps along the unit in-plane direction, one pixel-and-a-bit at a time.
    auto direction = [&](double sx, double sy, double& dx, double& dy) {
        const Eigen::Vector3d vel = wind.sampleAt(world(sx, sy), o.time).velocity;
        dx = vel[a], dy = -vel[b];
        const double len = std::hypot(dx, dy);
        if (len < 1e-6 * maxSpeed) return false;
        dx /= len, dy /= len;
        return true;
    };
    auto plot = [&](double x, double y, std::uint8_t colour) {
        const int ix = static_cast<int>(x), iy = static_cast<int>(y);
        if (ix < 0 || iy < 0 || ix >= width || iy >= height || image.at(ix, iy) == 200) return false;
        image.at(ix, iy) = colour;
        return true;
    };
    const int spacing = std::max(12, width / 28);
    for (int sy = spacing / 2; sy < height; sy += spacing) {
        for (int sx = spacing / 2; sx < width; sx += spacing) {
            if (image.at(sx, sy) == 200) continue;
            for (double sense : {1.0, -1.0}) {
                double x = sx, y = sy;
                for (int step = 0; step < spacing * 2; ++step) {
                    double dx, dy, mx, my;
                    if (!direction(x, y, dx, dy)) break;
                    if (!direction(x + 0.6 * sense * dx, y + 0.6 * sense * dy, mx, my)) break;
                    x += 1.2 * sense * mx, y += 1.2 * sense * my;
                    if (!plot(x, y, 201)) break;
                }
            }
            // An arrowhead at the seed, pointing downstream.
            double dx, dy;
            if (direction(sx, sy, dx, dy)) {
                for (double side : {-1.0, 1.0}) {
                    const double bx = -dx * 0.8 + side * -dy * 0.6, by = -dy * 0.8 + side * dx * 0.6;
                    for (double t = 0; t <= 5.0; t += 0.5) plot(sx + 3 * dx + t * bx, sy + 3 * dy + t * by, 202);
                }
                for (double t = -3; t <= 3; t += 0.5) plot(sx + t * dx, sy + t * dy, 202);
            }
        }
    }
    return slice;
}

}  // namespace windfx
