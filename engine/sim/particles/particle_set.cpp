#include "engine/sim/particles/particle_set.h"

#include <algorithm>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "core/parallel.h"

namespace windfx {

void ParticleSet::resize(std::size_t n)
{
    const std::size_t before = size();
    forEachColumn([n](auto& column) { column.resize(n); });
    // The new particles' other hit columns are the zeros of no hit already.
    if (mTracksHits)
        std::fill(hittime.begin() + static_cast<std::ptrdiff_t>(std::min(n, before)), hittime.end(), kNoHit);
}

void ParticleSet::setTracksHits(bool tracksHits)
{
    if (tracksHits == mTracksHits) return;
    const std::size_t n = size();
    mTracksHits = tracksHits;
    forEachHitColumnMember([&](auto member) {
        auto& column = this->*member;
        std::remove_reference_t<decltype(column)>().swap(column);
        if (tracksHits) column.resize(n);
    });
    clearHits();
}

void ParticleSet::clearHits()
{
    if (!mTracksHits) return;
    forEachHitColumnMember([&](auto member) {
        auto& column = this->*member;
        std::fill(column.begin(), column.end(), member == &ParticleSet::hittime ? kNoHit : 0.0f);
    });
}

void ParticleSet::deriveAppearance(std::shared_ptr<const ParticleAppearance> appearance)
{
    if (!appearance) throw std::logic_error("ParticleSet::deriveAppearance: no appearance");
    mKeepsAppearance = false;
    mAppearance = std::move(appearance);
    for (Column<float>* column : {&pscale, &cr, &cg, &cb}) Column<float>().swap(*column);
}

void ParticleSet::findVelocityFromWind(const WindVelocity& velocity)
{
    mKeepsVelocity = false;
    mWindVelocity = velocity;
    for (Column<float>* column : {&vx, &vy, &vz}) Column<float>().swap(*column);
}

void ParticleSet::keepVelocityOfTheWind()
{
    if (mKeepsVelocity) return;
    for (Column<float>* column : {&vx, &vy, &vz}) column->resize(size());
    mWindVelocity.sampleInParallel(std::as_const(*this).positions(), velocities());
    mKeepsVelocity = true;
}

void ParticleSet::borrowVelocityColumns(Column<float>& x, Column<float>& y, Column<float>& z)
{
    if (mKeepsVelocity) throw std::logic_error("ParticleSet::borrowVelocityColumns: the set keeps its own");
    vx.swap(x), vy.swap(y), vz.swap(z);
    mKeepsVelocity = true;
    for (Column<float>* column : {&vx, &vy, &vz}) column->resize(size());
}

void ParticleSet::returnVelocityColumns(Column<float>& x, Column<float>& y, Column<float>& z,
                                        const WindVelocity& velocity)
{
    vx.swap(x), vy.swap(y), vz.swap(z);
    for (Column<float>* column : {&vx, &vy, &vz}) column->clear();
    mKeepsVelocity = false;
    mWindVelocity = velocity;
}

Vec3f ParticleSet::velocityAt(std::size_t i) const
{
    if (mKeepsVelocity) return {vx[i], vy[i], vz[i]};
    Vec3f v;
    mWindVelocity.sample({&px[i], &py[i], &pz[i], 1}, {&v.x, &v.y, &v.z, 1});
    return v;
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
    forEachIndex(0, columns.size(), [&](std::size_t c) { columns[c](); });
    resize(front);
    return removed;
}

void ParticleSet::append(const ParticleSet& other)
{
    if (other.mKeepsAppearance != mKeepsAppearance || other.mKeepsVelocity != mKeepsVelocity)
        throw std::logic_error("ParticleSet::append: the sets keep other columns");
    forEachColumnMember(columns(), [&](auto member) {
        auto& column = this->*member;
        const auto& from = other.*member;
        column.insert(column.end(), from.begin(), from.end());
    });
}

void ParticleSet::assignConcatenation(const std::vector<const ParticleSet*>& parts)
{
    if (parts.empty()) {
        resize(0);
        return;
    }
    const ParticleSet& first = *parts.front();
    if (first.mTracksDrift != mTracksDrift || first.mTracksRotation != mTracksRotation ||
        first.mTracksHits != mTracksHits || first.mKeepsAppearance != mKeepsAppearance ||
        first.mKeepsVelocity != mKeepsVelocity) {
        *this = ParticleSet(first.mTracksDrift, first.mTracksRotation, first.mTracksHits, first.mKeepsAppearance);
        mKeepsVelocity = first.mKeepsVelocity;
    }
    mAppearance = first.mAppearance;
    mWindVelocity = first.mWindVelocity;
    std::vector<std::size_t> starts;
    std::size_t n = 0;
    for (const ParticleSet* part : parts) starts.push_back(n), n += part->size();
    // A column reused and too small grows with room to spare, so a growing run reallocates every few
    // frames, not every frame; it is emptied first, so reallocating copies nothing. A new column
    // gets exactly its size.
    std::vector<std::function<void(std::size_t)>> copies;
    forEachColumnMember(columns(), [&](auto member) {
        auto& column = this->*member;
        if (column.capacity() < n) {
            const bool reused = column.capacity() > 0;
            column.clear();
            column.reserve(reused ? n + n / 8 : n);
        }
        column.resize(n);
        copies.push_back([this, member, &parts, &starts](std::size_t i) {
            const auto& from = parts[i]->*member;
            std::copy(from.begin(), from.end(), (this->*member).begin() + static_cast<std::ptrdiff_t>(starts[i]));
        });
    });
    forEachIndex(0, copies.size() * parts.size(), [&](std::size_t k) { copies[k / parts.size()](k % parts.size()); });
}

ParticleSet ParticleSet::gather(const std::vector<ParticleSet*>& parts)
{
    if (parts.empty()) return ParticleSet();
    const ParticleSet& first = *parts.front();
    ParticleSet all(first.mTracksDrift, first.mTracksRotation, first.mTracksHits, first.mKeepsAppearance);
    all.mKeepsVelocity = first.mKeepsVelocity;
    all.mAppearance = first.mAppearance;
    all.mWindVelocity = first.mWindVelocity;
    std::size_t n = 0;
    for (const ParticleSet* part : parts) n += part->size();
    forEachColumnMember(all.columns(), [&](auto member) {
        auto& column = all.*member;
        column.reserve(n);
        for (ParticleSet* part : parts) {
            auto& from = part->*member;
            column.insert(column.end(), from.begin(), from.end());
            std::remove_reference_t<decltype(from)>().swap(from);
        }
    });
    return all;
}

void ParticleSet::scatter(const std::vector<ParticleSet*>& parts, const std::vector<std::size_t>& counts)
{
    std::size_t n = 0;
    for (std::size_t c : counts) n += c;
    if (parts.size() != counts.size() || n != size())
        throw std::logic_error("ParticleSet::scatter: counts do not add up");
    for (const ParticleSet* part : parts) {
        if (part->mKeepsAppearance && !mKeepsAppearance)
            throw std::logic_error("ParticleSet::scatter: a part keeps the appearance this set does not");
        if (part->mKeepsVelocity && !mKeepsVelocity)
            throw std::logic_error("ParticleSet::scatter: a part keeps the velocities this set does not");
    }
    // A part that finds its appearance from the ids takes no pscale or colour columns, one that
    // finds v from the wind no velocity columns.
    forEachColumnMember(columns(), [&](auto member) {
        auto& column = this->*member;
        bool appearance = false, velocity = false;
        if constexpr (std::is_same_v<decltype(member), Column<float> ParticleSet::*>) {
            appearance = member == &ParticleSet::pscale || member == &ParticleSet::cr || member == &ParticleSet::cg ||
                         member == &ParticleSet::cb;
            velocity = member == &ParticleSet::vx || member == &ParticleSet::vy || member == &ParticleSet::vz;
        }
        std::size_t at = 0;
        for (std::size_t i = 0; i < parts.size(); ++i) {
            if ((appearance && !parts[i]->mKeepsAppearance) || (velocity && !parts[i]->mKeepsVelocity)) {
                at += counts[i];
                continue;
            }
            auto& to = parts[i]->*member;
            to.assign(column.begin() + static_cast<std::ptrdiff_t>(at),
                      column.begin() + static_cast<std::ptrdiff_t>(at + counts[i]));
            at += counts[i];
        }
        std::remove_reference_t<decltype(column)>().swap(column);
    });
}

std::string ParticleSet::describe(std::size_t maxParticles) const
{
    std::ostringstream os;
    os << size() << " particle(s)";
    for (std::size_t i = 0; i < size() && i < maxParticles; ++i) {
        const Vec3f v = mKeepsVelocity || mWindVelocity.wind ? velocityAt(i) : Vec3f{0.0f, 0.0f, 0.0f};
        os << "\n  id=" << id[i] << " P=(" << px[i] << ", " << py[i] << ", " << pz[i] << ") v=(" << v.x << ", " << v.y
           << ", " << v.z << ") age=" << age[i] << " life=" << life[i];
        if (mKeepsAppearance || mAppearance) os << " pscale=" << pscaleAt(i);
    }
    return os.str();
}

}  // namespace windfx
