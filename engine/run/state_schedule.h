#pragma once
// When a run saves its resume state. A save writes every particle's columns (about 58 bytes a
// smoke particle) and waits for the disk: saved after every frame it took more of the writer's
// time than the frames themselves (4.3 s of 7.5 s for `windfx run smoke --particle-scale 16`).
// So the state is saved at the run's first frame, then whenever the wall time since the last save
// ended is at least kRatio times what that save took, and always at the run's last frame and when
// the run stops: states take at most about 1/(1 + kRatio) of the time. A kill loses at most the
// frames since the last save (about ten saves' time: a second of a run of 10⁶ particles), which a
// resume simulates again, writing the same bytes.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace windfx {

class StateSchedule {
public:
    static constexpr double kRatio = 10.0;

    explicit StateSchedule(double ratio = kRatio) : mRatio(ratio) {}

    /// Whether the state of `frame` is saved at `now` (s, steady clock); the run's last frame
    /// always is. Main thread.
    bool due(std::int64_t frame, std::int64_t lastFrame, double now = clock()) const
    {
        const double lastEnd = mLastEnd.load();
        if (frame >= lastFrame || lastEnd == kNever) return true;
        return now - lastEnd >= mRatio * mLastSeconds.load();
    }
    /// A save that took `seconds` ended at `now`. Writer thread.
    void saved(double seconds, double now = clock())
    {
        mLastSeconds.store(seconds);
        mLastEnd.store(now);
    }
    static double clock()
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    }

private:
    static constexpr double kNever = -1.0;
    double mRatio;
    std::atomic<double> mLastEnd{kNever};
    std::atomic<double> mLastSeconds{0.0};
};

}  // namespace windfx
