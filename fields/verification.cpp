#include "fields/verification.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/parallel.h"

namespace windfx {

namespace {

double minimumDistance(const std::vector<Obstacle>& obstacles, const Vec3d& x)
{
    double d = std::numeric_limits<double>::infinity();
    for (const Obstacle& o : obstacles) d = std::min(d, o.distanceAt(x).distance);
    return d;
}

bool inside(const Vec3d& x, const VerifyOptions& o)
{
    return x.x >= o.min.x && x.x <= o.max.x && x.y >= o.min.y && x.y <= o.max.y && x.z >= o.min.z && x.z <= o.max.z;
}

double finiteDifferenceDivergence(const VelocitySampler& sampler, const Vec3d& x, double step)
{
    double div = 0.0;
    for (int a = 0; a < 3; ++a) {
        Vec3d plus = x, minus = x;
        plus[a] += step, minus[a] -= step;
        div += (sampler(plus).velocity[a] - sampler(minus).velocity[a]) / (2.0 * step);
    }
    return div;
}

// Points on an obstacle's surface inside the box: analytic placements for spheres, boxes and
// the ground; for a level set, lattice points near it projected onto its zero set by Newton.
std::vector<Vec3d> surfacePoints(const Obstacle& posed, const VerifyOptions& options, int n)
{
    // Found in the rest pose, then placed where the obstacle is.
    Obstacle o = posed;
    o.pose.reset();
    std::vector<Vec3d> points;
    std::visit(
        [&](const auto& s) {
            using S = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<S, SphereObstacle>) {
                const int count = 4 * n * n;  // Fibonacci sphere
                for (int i = 0; i < count; ++i) {
                    const double z = 1.0 - (2.0 * i + 1.0) / count, r = std::sqrt(1.0 - z * z);
                    const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
                    points.push_back(s.center + s.radius * Vec3d{r * std::cos(phi), r * std::sin(phi), z});
                }
            } else if constexpr (std::is_same_v<S, BoxObstacle>) {
                for (int axis = 0; axis < 3; ++axis) {
                    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                    for (double side : {-1.0, 1.0}) {
                        for (int i = 0; i < n; ++i) {
                            for (int j = 0; j < n; ++j) {
                                Vec3d p = s.center;
                                p[axis] += side * s.halfSize[axis];
                                p[u] += s.halfSize[u] * (2.0 * (i + 0.5) / n - 1.0);
                                p[v] += s.halfSize[v] * (2.0 * (j + 0.5) / n - 1.0);
                                points.push_back(p);
                            }
                        }
                    }
                }
            } else if constexpr (std::is_same_v<S, GroundObstacle>) {
                for (int i = 0; i < n; ++i) {
                    for (int j = 0; j < n; ++j) {
                        points.push_back({options.min.x + (options.max.x - options.min.x) * (i + 0.5) / n,
                                          options.min.y + (options.max.y - options.min.y) * (j + 0.5) / n, s.height});
                    }
                }
            } else {
                Vec3d lo, hi;
                s.bounds(lo, hi);
                for (int i = 0; i < n; ++i) {
                    for (int j = 0; j < n; ++j) {
                        for (int k = 0; k < n; ++k) {
                            Vec3d p{lo.x + (hi.x - lo.x) * (i + 0.5) / n, lo.y + (hi.y - lo.y) * (j + 0.5) / n,
                                    lo.z + (hi.z - lo.z) * (k + 0.5) / n};
                            const double reach = 2.0 * length(hi - lo) / n;
                            if (std::abs(o.distanceAt(p).distance) > reach) continue;
                            for (int step = 0; step < 30; ++step) {
                                const DistanceSample d = o.distanceAt(p);
                                const double g2 = dot(d.gradient, d.gradient);
                                if (!(g2 > 1e-12)) break;
                                p = p - (d.distance / g2) * d.gradient;
                            }
                            if (std::abs(o.distanceAt(p).distance) < 1e-9) points.push_back(p);
                        }
                    }
                }
            }
        },
        o.shape);
    if (posed.pose)
        for (Vec3d& p : points) p = posed.pose->state.place(p, posed.pose->restCentre);
    return points;
}

std::string format(const char* what, double value, const char* comparison, double limit)
{
    std::ostringstream os;
    os << what << " " << value << " " << comparison << " " << limit;
    return os.str();
}

}  // namespace

VerifyReport verifyWind(const VelocitySampler& sampler, const std::vector<Obstacle>& obstacles,
                        const VerifyOptions& options, double smallestFeature)
{
    VerifyReport report;
    const int n = std::max(2, options.resolution);
    const Vec3d extent = options.max - options.min;
    const double spacing = std::max({extent.x, extent.y, extent.z}) / (n - 1);
    // The difference step: the lattice spacing, or finer where the wind has finer features,
    // so the measured order is the asymptotic one.
    report.step = std::min(spacing, std::isfinite(smallestFeature) ? smallestFeature / 8.0 : spacing);

    std::vector<Vec3d> lattice;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const Vec3d x{options.min.x + extent.x * i / (n - 1), options.min.y + extent.y * j / (n - 1),
                              options.min.z + extent.z * k / (n - 1)};
                // Leave out solids and a thin shell round them (the field inside has no meaning).
                if (minimumDistance(obstacles, x) > 2.0 * report.step) lattice.push_back(x);
            }
    report.samples = static_cast<int>(lattice.size());
    if (lattice.empty()) {
        report.failures.push_back("no lattice point lies in the air: the domain is inside the obstacles");
        return report;
    }

    struct PointResult {
        double analytic, curl, speed, fd, fdHalf;
    };
    std::vector<PointResult> results(lattice.size());
    forEachChunk(lattice.size(), 64, [&](std::size_t begin, std::size_t end) {
        for (std::size_t p = begin; p != end; ++p) {
            const WindSample s = sampler(lattice[p]);
            const Eigen::Matrix3d& J = s.jacobian;
            const Eigen::Vector3d curl(J(2, 1) - J(1, 2), J(0, 2) - J(2, 0), J(1, 0) - J(0, 1));
            results[p] = {std::abs(J.trace()), curl.norm(), s.velocity.norm(),
                          std::abs(finiteDifferenceDivergence(sampler, lattice[p], report.step)),
                          std::abs(finiteDifferenceDivergence(sampler, lattice[p], 0.5 * report.step))};
        }
    });
    // The worst points' local orders: the largest differences at δ, again at δ/2 and δ/4.
    {
        std::vector<std::size_t> order(results.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        const std::size_t worst = std::min<std::size_t>(VerifyTolerances::kWorstPoints, order.size());
        std::partial_sort(order.begin(), order.begin() + worst, order.end(),
                          [&](std::size_t a, std::size_t b) { return results[a].fd > results[b].fd; });
        for (std::size_t k = 0; k < worst; ++k) {
            const std::size_t p = order[k];
            const double half = results[p].fdHalf;
            const double quarter = std::abs(finiteDifferenceDivergence(sampler, lattice[p], 0.25 * report.step));
            // At rounding level the difference says nothing about the field.
            const double floor = 1e-9 * std::max(results[p].curl, results[p].speed / report.step);
            if (!(half > floor && quarter > floor)) continue;
            const double local = std::log2(half / quarter);
            if (!report.worstLocalOrder || local < *report.worstLocalOrder) {
                report.worstLocalOrder = local;
                report.worstLocalAt = lattice[p];
            }
        }
    }
    double sumAnalytic = 0, sumFd = 0, sumFdHalf = 0;
    for (const PointResult& r : results) {
        report.meanCurl += r.curl, report.meanSpeed += r.speed;
        sumAnalytic += r.analytic, sumFd += r.fd, sumFdHalf += r.fdHalf;
        report.analyticMax = std::max(report.analyticMax, r.analytic);
        report.fdMax = std::max(report.fdMax, r.fd);
    }
    const double count = static_cast<double>(results.size());
    report.meanCurl /= count, report.meanSpeed /= count;
    report.normaliser = std::max(report.meanCurl, report.meanSpeed / std::max({extent.x, extent.y, extent.z}));
    if (!(report.normaliser > 0)) report.normaliser = 1.0;  // still air: nothing to divide by
    report.analyticMax /= report.normaliser, report.analyticMean = sumAnalytic / count / report.normaliser;
    report.fdMax /= report.normaliser, report.fdMean = sumFd / count / report.normaliser;
    report.fdMeanHalf = sumFdHalf / count / report.normaliser;
    if (report.fdMean > 1e-12 && report.fdMeanHalf > 1e-12) report.order = std::log2(report.fdMean / report.fdMeanHalf);

    for (const Obstacle& o : obstacles) {
        for (const Vec3d& x : surfacePoints(o, options, 24)) {
            if (!inside(x, options)) continue;
            // A surface point inside another obstacle is not a surface of the air.
            bool covered = false;
            for (const Obstacle& other : obstacles) covered |= &other != &o && other.distanceAt(x).distance < 0.0;
            if (covered) continue;
            const Vec3d g = o.distanceAt(x).gradient;
            Eigen::Vector3d normal(g.x, g.y, g.z);
            if (normal.norm() == 0) continue;
            normal.normalize();
            // Relative to the surface: a moving one carries the air with it (u·n = V·n).
            const Vec3d own = o.velocityAt(x);
            const Eigen::Vector3d relative = sampler(x).velocity - Eigen::Vector3d(own.x, own.y, own.z);
            const double flow = std::abs(relative.dot(normal)) / std::max(report.meanSpeed, 1e-300);
            report.normalFlowMax = std::max(report.normalFlowMax, flow);
            ++report.surfaceSamples;
        }
    }

    const VerifyTolerances& tol = report.tolerances;
    if (!(report.analyticMax <= tol.analyticDivergence)) {
        report.failures.push_back(format("analytic divergence: max |div u| / mean |curl u| =", report.analyticMax, ">",
                                         tol.analyticDivergence));
    }
    if (report.order && !(*report.order >= tol.minimumOrder)) {
        report.failures.push_back(
            format("finite-difference divergence does not vanish as the step halves: observed order", *report.order,
                   "<", tol.minimumOrder));
    }
    if (report.worstLocalOrder && !(*report.worstLocalOrder >= tol.minimumLocalOrder)) {
        std::ostringstream os;
        os << "finite-difference divergence does not vanish where it is largest: local order "
           << *report.worstLocalOrder << " < " << tol.minimumLocalOrder << " at " << report.worstLocalAt;
        report.failures.push_back(os.str());
    }
    if (!(report.normalFlowMax <= tol.normalFlow)) {
        report.failures.push_back(format(
            "wind through an obstacle surface: max |u.n| / mean |u| =", report.normalFlowMax, ">", tol.normalFlow));
    }
    return report;
}

ObstacleEffect measureObstacleEffect(const WindField& wind, const VerifyOptions& options)
{
    ObstacleEffect e;
    const WindField free(wind.terms(), {});
    const int n = std::max(2, options.resolution);
    const Vec3d extent = options.max - options.min;
    std::vector<Vec3d> lattice;
    lattice.reserve(std::size_t(n) * n * n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                lattice.push_back({options.min.x + extent.x * i / (n - 1), options.min.y + extent.y * j / (n - 1),
                                   options.min.z + extent.z * k / (n - 1)});
    // Inside a solid the wind is the solid's own velocity; how far from it is measured there.
    const std::vector<Obstacle> obstacles = wind.posedObstacles(options.time);
    // The air inside moves as the wind carries it: a sequence's fitted rigid motion.
    std::vector<RigidState> carried;
    for (const Obstacle& o : obstacles) carried.push_back(o.carriedMotion());
    struct PointResult {
        double with, without, distance;
    };
    std::vector<PointResult> results(lattice.size());
    forEachChunk(lattice.size(), 256, [&](std::size_t begin, std::size_t end) {
        for (std::size_t p = begin; p != end; ++p) {
            const Eigen::Vector3d u = wind.sampleAt(lattice[p], options.time).velocity;
            double distance = std::numeric_limits<double>::infinity();
            Eigen::Vector3d own = Eigen::Vector3d::Zero();
            for (std::size_t k = 0; k < obstacles.size(); ++k) {
                const Obstacle& o = obstacles[k];
                const double d = o.distanceAt(lattice[p]).distance;
                if (d < distance) {
                    distance = d;
                    const Vec3d v = o.pose ? carried[k].velocityAt(lattice[p]) : o.velocityAt(lattice[p]);
                    own = {v.x, v.y, v.z};
                }
            }
            results[p] = {(distance < 0.0 ? u - own : u).norm(),
                          free.sampleAt(lattice[p], options.time).velocity.norm(), distance};
        }
    });
    // A moving solid stirs still air: the speed to compare with is its own as well as the free wind's.
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
        const Obstacle& o = obstacles[k];
        Vec3d centre, half;
        if (!o.pose || !obstacleBox(o, centre, half)) continue;
        const double speed = length(carried[k].velocity) + length(carried[k].spin) * length(half);
        e.freeFastest = std::max(e.freeFastest, speed);
    }
    for (std::size_t p = 0; p < lattice.size(); ++p) {
        const PointResult& r = results[p];
        e.freeFastest = std::max(e.freeFastest, r.without);
        if (r.distance < 0.0) {
            ++e.interiorSamples;
            if (r.with > e.interiorMax) e.interiorMax = r.with, e.interiorAt = lattice[p];
        } else if (r.with > e.fastest) {
            e.fastest = r.with, e.fastestAt = lattice[p];
        }
    }
    return e;
}

VerifyReport verifyWind(const WindField& wind, const VerifyOptions& options)
{
    VerifyReport report = verifyWind([&](const Vec3d& x) { return wind.sampleAt(x, options.time); },
                                     wind.posedObstacles(options.time), options, wind.smallestFeature());
    if (wind.obstacles().empty()) return report;
    const ObstacleEffect e = measureObstacleEffect(wind, options);
    report.fastest = e.fastest, report.fastestAt = e.fastestAt, report.freeFastest = e.freeFastest;
    report.interiorSamples = e.interiorSamples, report.interiorMax = e.interiorMax, report.interiorAt = e.interiorAt;
    if (e.freeFastest > 0.0) report.speedUp = e.fastest / e.freeFastest;
    const VerifyTolerances& tol = report.tolerances;
    if (report.speedUp && !(*report.speedUp <= tol.maximumSpeedUp)) {
        std::ostringstream os;
        os << "the obstacles make wind: " << e.fastest << " m/s at " << e.fastestAt << ", " << *report.speedUp
           << " x the fastest without them (" << e.freeFastest << " m/s) > " << tol.maximumSpeedUp;
        report.failures.push_back(os.str());
    }
    if (!(e.interiorMax <= tol.interiorWind * std::max(e.freeFastest, 1e-300))) {
        std::ostringstream os;
        os << "wind inside a solid: " << e.interiorMax << " m/s at " << e.interiorAt;
        report.failures.push_back(os.str());
    }
    return report;
}

}  // namespace windfx
