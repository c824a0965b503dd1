#include "fields/time_window.h"

#include <sstream>

#include "core/preset_table.h"

namespace windfx {

TimeWindow parseTimeWindow(const PresetTable& table)
{
    TimeWindow window;
    // The fallbacks (±∞) are returned as they are; only given values are range-checked.
    window.start = table.number("start", window.start, Range::between(-1e9, 1e9));
    window.end = table.number("end", window.end, Range::between(-1e9, 1e9));
    if (window.end < window.start) table.fail("end", "the end must not come before the start");
    window.fade = table.number("fade", window.fade, Range::between(0.0, 1e9));
    return window;
}

std::string TimeWindow::describe() const
{
    if (isAlways()) return "always";
    std::ostringstream os;
    os << "from " << start << " s to " << end << " s, fade " << fade << " s";
    return os.str();
}

}  // namespace windfx
