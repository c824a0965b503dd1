#include "emitters/emission_schedule.h"

#include <algorithm>
#include <cmath>

namespace windfx {

namespace {

// The keyed rate, ignoring [start, stop): linear between keys, held outside them.
double keyedRate(const std::vector<RateKey>& keys, double t)
{
    if (t <= keys.front().time) return keys.front().rate;
    if (t >= keys.back().time) return keys.back().rate;
    const auto next =
        std::upper_bound(keys.begin(), keys.end(), t, [](double v, const RateKey& k) { return v < k.time; });
    const RateKey& b = *next;
    const RateKey& a = *(next - 1);
    const double f = (t - a.time) / (b.time - a.time);
    return a.rate + f * (b.rate - a.rate);
}

}  // namespace

EmissionSchedule::EmissionSchedule(const EmissionScheduleDef& def) : mDef(def)
{
    // Between consecutive breaks the rate is linear, so its integral is exact by the trapezoid.
    mBreaks.push_back(std::max(0.0, def.start));
    for (const RateKey& k : def.rate)
        if (k.time > mBreaks.front() && k.time < def.stop) mBreaks.push_back(k.time);
    if (std::isfinite(def.stop) && def.stop > mBreaks.front()) mBreaks.push_back(def.stop);
    mCumulative.assign(mBreaks.size(), 0.0);
    for (std::size_t i = 1; i < mBreaks.size(); ++i) {
        const double a = mBreaks[i - 1], b = mBreaks[i];
        mCumulative[i] = mCumulative[i - 1] + 0.5 * (b - a) * (keyedRate(def.rate, a) + keyedRate(def.rate, b));
    }
}

double EmissionSchedule::rate(double t) const
{
    if (t < mDef.start || t >= mDef.stop || t < 0.0) return 0.0;
    return keyedRate(mDef.rate, t);
}

double EmissionSchedule::continuousCount(double t) const
{
    if (t <= mBreaks.front() || !(mDef.stop > mBreaks.front())) return 0.0;
    const bool stopped = std::isfinite(mDef.stop) && t >= mDef.stop;
    if (stopped && mBreaks.size() > 1) return mCumulative.back();
    const std::size_t i =
        static_cast<std::size_t>(std::upper_bound(mBreaks.begin(), mBreaks.end(), t) - mBreaks.begin()) - 1;
    const double a = mBreaks[i];
    return mCumulative[i] + 0.5 * (t - a) * (keyedRate(mDef.rate, a) + keyedRate(mDef.rate, t));
}

double EmissionSchedule::continuousTimeOfCount(double c) const
{
    // The segment where the cumulative count reaches c, then the root of the quadratic
    // r_a d + ½ s d² = c − C_a, in the form that stays accurate when s is small.
    if (!(mDef.stop > mBreaks.front())) return std::numeric_limits<double>::infinity();
    const std::size_t i =
        static_cast<std::size_t>(std::lower_bound(mCumulative.begin(), mCumulative.end(), c) - mCumulative.begin());
    std::size_t segment;
    if (i == 0) {
        segment = 0;
    } else if (i < mCumulative.size()) {
        segment = i - 1;
    } else {
        // Beyond the last break: the rate holds (0 after a finite stop).
        if (std::isfinite(mDef.stop)) return std::numeric_limits<double>::infinity();
        segment = mBreaks.size() - 1;
    }
    const double a = mBreaks[segment], remaining = c - mCumulative[segment];
    const double ra = keyedRate(mDef.rate, a);
    const double b = segment + 1 < mBreaks.size() ? mBreaks[segment + 1] : a + 1.0;
    const double slope = segment + 1 < mBreaks.size() ? (keyedRate(mDef.rate, b) - ra) / (b - a) : 0.0;
    // Rounding can take the discriminant just below 0 where the rate falls to 0 at the segment's end.
    const double denominator = ra + std::sqrt(std::max(0.0, ra * ra + 2.0 * slope * remaining));
    if (!(denominator > 0.0)) return std::numeric_limits<double>::infinity();
    return a + 2.0 * remaining / denominator;
}

double EmissionSchedule::expectedCount(double t) const
{
    double bursts = 0.0;
    for (const Burst& b : mDef.bursts)
        if (b.time <= t) bursts += static_cast<double>(b.count);
    return continuousCount(t) + bursts;
}

double EmissionSchedule::timeOfCount(double c) const
{
    double bursts = 0.0;
    for (const Burst& b : mDef.bursts) {
        // Before this burst E = continuous + bursts so far.
        if (continuousCount(b.time) + bursts >= c) return continuousTimeOfCount(c - bursts);
        bursts += static_cast<double>(b.count);
        if (continuousCount(b.time) + bursts >= c) return b.time;
    }
    return continuousTimeOfCount(c - bursts);
}

}  // namespace windfx
