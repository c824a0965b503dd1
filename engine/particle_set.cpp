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
    // Each hole nearest the front is filled with the survivor nearest the back, so a step moves
    // one particle per death instead of every particle behind the first hole (a stable removal
    // moved about the whole population each step). The moves depend only on the flags.
    const std::size_t n = size();
    std::vector<std::pair<std::size_t, std::size_t>> moves;  // (from, to)
    std::size_t front = 0, back = n;                         // [0, front) survives; [back, n) is dead or moved away
    for (;;) {
        while (front < back && !dead[front]) ++front;
        while (back > front && dead[back - 1]) --back;
        if (front == back) break;
        moves.emplace_back(--back, front++);
    }
    const std::size_t removed = n - front;
    if (removed == 0) return 0;
    // The columns are independent, so they are moved in parallel without the result depending
    // on threads.
    std::vector<std::function<void()>> columns;
    forEachColumn([&](auto& column) {
        columns.emplace_back([&column, &moves] {
            for (const auto& [from, to] : moves) column[to] = column[from];
        });
    });
    tbb::parallel_for(std::size_t(0), columns.size(), [&](std::size_t c) { columns[c](); });
    resize(front);
    return removed;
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
