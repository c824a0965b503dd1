#pragma once
// When a wind primitive acts: a weight w(t) in [0, 1] that multiplies its potential. w rises
// from 0 to 1 over `fade` seconds after `start` and falls back over `fade` seconds before `end`
// (smootherstep, so the wind stays smooth in time). Multiplying ψ by a function of time alone
// keeps it a vector potential: the wind stays divergence-free at every instant.
//
// Keys, on every primitive table:
// | key   | type   | unit | default | range | meaning                          |
// |-------|--------|------|---------|-------|----------------------------------|
// | start | number | s    | −∞      |       | the primitive acts from here     |
// | end   | number | s    | +∞      | ≥ start | … until here                   |
// | fade  | number | s    | 0       | ≥ 0   | ramp length at each end          |
#include <limits>
#include <string>

#include "fields/smooth_step.h"

namespace windfx {

class PresetTable;

struct TimeWindow {
    double start = -std::numeric_limits<double>::infinity();  // s
    double end = std::numeric_limits<double>::infinity();     // s
    double fade = 0.0;                                        // s

    bool isAlways() const
    {
        return start == -std::numeric_limits<double>::infinity() && end == std::numeric_limits<double>::infinity();
    }

    double weight(double t) const
    {
        if (t < start || t > end) return 0.0;
        if (fade <= 0.0) return 1.0;
        const double rise = smootherstep((t - start) / fade).f;
        const double fall = smootherstep((end - t) / fade).f;
        return rise < fall ? rise : fall;
    }
    std::string describe() const;
};

/// Reads start, end and fade from a primitive's table.
TimeWindow parseTimeWindow(const PresetTable& table);

}  // namespace windfx
