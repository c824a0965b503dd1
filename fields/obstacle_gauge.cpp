#include "fields/obstacle_gauge.h"

#include <algorithm>

namespace windfx {

std::vector<GaugeCentre> gaugeCentres(const std::vector<Obstacle>& obstacles, bool hasGround, double groundHeight,
                                      double groundInfluence)
{
    std::vector<GaugeCentre> centres;
    for (const Obstacle& o : obstacles) {
        std::visit(
            [&](const auto& s) {
                using S = std::decay_t<decltype(s)>;
                if constexpr (!std::is_same_v<S, GroundObstacle>) {
                    Vec3d centre;
                    double radius, bottom;
                    if constexpr (std::is_same_v<S, LevelSetObstacle>) {
                        Vec3d lo, hi;
                        s.bounds(lo, hi);
                        centre = 0.5 * (lo + hi);
                        radius = 0.5 * length(hi - lo);
                        bottom = lo.z;
                    } else if constexpr (std::is_same_v<S, BoxObstacle>) {
                        centre = s.center;
                        radius = length(s.halfSize);
                        bottom = s.center.z - s.halfSize.z;
                    } else {
                        centre = s.center;
                        radius = s.radius;
                        bottom = s.center.z - s.radius;
                    }
                    // An obstacle whose ramp zone meets the ground's is centred at ground level, so
                    // the ground's boundary layer is not reversed at its foot; one clear of the
                    // ground is centred on itself. Either way the centre's ball of full weight
                    // covers the whole ramp zone.
                    double reach = radius + o.influence;
                    const bool grounded = hasGround && bottom - o.influence < groundHeight + groundInfluence;
                    if (grounded) {
                        reach += std::abs(centre.z - groundHeight);
                        centre.z = groundHeight;
                    }
                    centres.push_back({centre, reach, reach + std::max(o.influence, 0.5 * radius)});
                }
            },
            o.shape);
    }
    return centres;
}

}  // namespace windfx
