// The search every reader of a gstack does: a gstack's interval tops ascend bottom-up
// (format-spec/quadstack-format.md, the layering invariant), so "the first interval
// whose top is above z" is a binary search. Shared by the point and column queries
// (query.cpp) and the ray caster's window test (render_quadstack.cpp).
#pragma once

#include <cstdint>

namespace qs::detail {

// The first i in [lo, hi) with above(i), or hi when there is none; above must be false
// up to some index and true from there on (tops ascending).
template <typename Above>
inline uint32_t firstIntervalAbove(uint32_t lo, uint32_t hi, Above&& above) {
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (above(mid))
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

}  // namespace qs::detail
