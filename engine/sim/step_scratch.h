#pragma once
// The buffers a cohort's steps work in (births, the step's start positions, the death marks, the
// velocities of smoke, which keeps none between frames),
// lent from a pool for the length of one cohort's frame. Held per cohort they cost 14 bytes per
// particle for the whole run; lent, the pool holds only as many as cohorts run at once (about
// one per thread), each the size of a cohort. Every step overwrites what it reads, so which
// buffers a cohort is lent never shows in its particles.
#include <memory>
#include <mutex>
#include <vector>

#include "emitters/births.h"
#include "engine/sim/particles/collisions.h"

namespace windfx {

struct StepScratch {
    Births births;
    std::vector<float> birthDurations;  // each newborn's part of the step, s
    std::vector<std::uint8_t> dead, killed;
    // Where each particle was when the step began (a newborn: where it was born), for the
    // collisions' swept test; kept only when the wind has obstacles.
    std::vector<float> fromX, fromY, fromZ;
    std::vector<CollisionHit> hits;  // the step's, when the particles keep hits
    // The velocity columns of a set that holds none between frames (smoke: ParticleSet::keepsVelocity).
    Column<float> vx, vy, vz;
};

class StepScratchPool {
public:
    struct Return {
        StepScratchPool* pool;
        void operator()(StepScratch* s) const { pool->giveBack(s); }
    };
    using Lease = std::unique_ptr<StepScratch, Return>;

    /// A free scratch, or a new one when every one is lent (a thread waiting inside one cohort's
    /// loop may start another).
    Lease lend()
    {
        std::unique_ptr<StepScratch> s;
        {
            const std::lock_guard lock(mMutex);
            if (!mFree.empty()) s = std::move(mFree.back()), mFree.pop_back();
        }
        if (!s) s = std::make_unique<StepScratch>();
        return Lease(s.release(), Return{this});
    }

private:
    void giveBack(StepScratch* s)
    {
        std::unique_ptr<StepScratch> owned(s);
        const std::lock_guard lock(mMutex);
        mFree.push_back(std::move(owned));
    }

    std::mutex mMutex;
    std::vector<std::unique_ptr<StepScratch>> mFree;
};

}  // namespace windfx
