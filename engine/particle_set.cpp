#include "engine/particle_set.h"

#include <sstream>

namespace windfx {

void ParticleSet::resize(std::size_t n)
{
    forEachColumn([n](auto& column) { column.resize(n); });
}

void ParticleSet::reserve(std::size_t n)
{
    forEachColumn([n](auto& column) { column.reserve(n); });
}

std::size_t ParticleSet::removeIf(const std::vector<std::uint8_t>& dead)
{
    const std::size_t n = size();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (dead[i]) continue;
        if (kept != i) {
            forEachColumn([i, kept](auto& column) { column[kept] = column[i]; });
        }
        ++kept;
    }
    resize(kept);
    return n - kept;
}

std::string ParticleSet::describe(std::size_t maxParticles) const
{
    std::ostringstream os;
    os << size() << " particle(s)";
    for (std::size_t i = 0; i < size() && i < maxParticles; ++i) {
        os << "\n  id=" << id[i] << " P=(" << px[i] << ", " << py[i] << ", " << pz[i] << ") v=(" << vx[i] << ", "
           << vy[i] << ", " << vz[i] << ") age=" << age[i] << " life=" << life[i] << " pscale=" << pscale[i];
    }
    return os.str();
}

}  // namespace windfx
