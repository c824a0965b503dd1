#include "engine/particle_set.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <functional>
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
    std::vector<std::size_t> deadAt;
    for (std::size_t i = 0; i < n; ++i)
        if (dead[i]) deadAt.push_back(i);
    if (deadAt.empty()) return 0;
    // Each column closes the gaps with one block move per run of survivors; the columns are
    // independent, so they are compacted in parallel without the result depending on threads.
    std::vector<std::function<void()>> columns;
    forEachColumn([&](auto& column) {
        columns.emplace_back([&column, &deadAt, n] {
            auto to = column.begin() + static_cast<std::ptrdiff_t>(deadAt[0]);
            for (std::size_t k = 0; k < deadAt.size(); ++k) {
                const std::size_t from = deadAt[k] + 1, stop = k + 1 < deadAt.size() ? deadAt[k + 1] : n;
                to = std::copy(column.begin() + static_cast<std::ptrdiff_t>(from),
                               column.begin() + static_cast<std::ptrdiff_t>(stop), to);
            }
        });
    });
    tbb::parallel_for(std::size_t(0), columns.size(), [&](std::size_t c) { columns[c](); });
    resize(n - deadAt.size());
    return deadAt.size();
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
