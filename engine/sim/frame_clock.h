#pragma once
// Frame times. Frame f shows the state at t = f / fps; the simulation starts empty at t = 0
// (frame 0), so frame 1 already holds the first 1/fps seconds of particles. Every frame time is
// computed from integer counts, never accumulated; the step controller (step_controller.h) lands on
// it exactly. substepTime() gives the even split of a frame into `substeps`.
#include <cstdint>

namespace windfx {

class FrameClock {
public:
    FrameClock(double fps, int substeps) : mFps(fps), mSubsteps(substeps) {}

    /// Time of substep boundary s (0 ≤ s ≤ substeps) inside frame f, i.e. between f−1 and f.
    double substepTime(std::int64_t frame, int s) const
    {
        const std::int64_t n = (frame - 1) * mSubsteps + s;
        return static_cast<double>(n) / (mFps * mSubsteps);
    }
    double frameTime(std::int64_t frame) const { return substepTime(frame, mSubsteps); }
    double fps() const { return mFps; }
    int substeps() const { return mSubsteps; }

private:
    double mFps;
    int mSubsteps;
};

}  // namespace windfx
