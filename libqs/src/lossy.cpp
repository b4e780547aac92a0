// Lossy SBR transforms (docs/ARCHITECTURE.md §3; qs/lossy.h) and their error measurement.
//
// Every transform works column by column on runs and keeps the SBR's rules (tops
// strictly increasing up to d, adjacent runs of different values), so the QuadStack
// built from the result satisfies the ordering invariant by construction: no repair
// step is needed after quantisation because the quantiser is monotone and shared by
// all tops.
#include "qs/lossy.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <queue>
#include <string>

#include "qs/detail/parallel.h"

namespace qs {

namespace {

struct Run {
    uint32_t attr, bottom, top;
};

void pushMerged(std::vector<Run>& runs, const Run& r) {
    if (r.top <= r.bottom) return;
    if (!runs.empty() && runs.back().attr == r.attr)
        runs.back().top = r.top;
    else
        runs.push_back(r);
}

// Value map of the attribute tolerance: sorted distinct values -> representative.
struct ValueMap {
    std::vector<uint32_t> values, rep;
    uint32_t operator()(uint32_t v) const {
        const auto it = std::lower_bound(values.begin(), values.end(), v);
        return rep[size_t(it - values.begin())];
    }
};

ValueMap clusterValues(const Sbr& sbr, uint32_t tolerance, std::optional<uint32_t> nodata) {
    ValueMap m;
    m.values = sbr.attrArray();
    std::sort(m.values.begin(), m.values.end());
    m.values.erase(std::unique(m.values.begin(), m.values.end()), m.values.end());
    std::vector<uint64_t> count(m.values.size(), 0);
    for (uint64_t c = 0; c < sbr.dims().columns(); ++c) {
        const auto a = sbr.attrs(c), t = sbr.tops(c);
        for (size_t r = 0; r < a.size(); ++r) {
            const size_t i = size_t(std::lower_bound(m.values.begin(), m.values.end(), a[r]) - m.values.begin());
            count[i] += t[r] - (r ? t[r - 1] : 0);
        }
    }
    m.rep = m.values;
    // Greedy from the lowest value: the fewest clusters of span <= tolerance; each maps to
    // its most frequent member, so every voxel moves by at most `tolerance`.
    for (size_t i = 0; i < m.values.size();) {
        if (nodata && m.values[i] == *nodata) {
            ++i;
            continue;
        }
        size_t j = i, best = i;
        std::vector<size_t> members;
        while (j < m.values.size() && uint64_t(m.values[j]) - m.values[i] <= tolerance) {
            if (!(nodata && m.values[j] == *nodata)) {
                members.push_back(j);
                if (count[j] > count[best]) best = j;
            }
            ++j;
        }
        for (size_t k : members) m.rep[k] = m.values[best];
        i = j;
    }
    return m;
}

// Folds runs thinner than `minThickness`, thinnest first (ties: lowest).
uint64_t foldThin(std::vector<Run>& runs, uint32_t minThickness) {
    const size_t n = runs.size();
    if (n < 2) return 0;
    std::vector<uint32_t> prev(n), next(n);
    std::vector<uint8_t> alive(n, 1);
    for (size_t i = 0; i < n; ++i) {
        prev[i] = uint32_t(i - 1);  // UINT32_MAX for the first
        next[i] = uint32_t(i + 1);  // n for the last
    }
    using Entry = std::pair<uint32_t, uint32_t>;  // (thickness, index)
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
    auto thick = [&](uint32_t i) { return runs[i].top - runs[i].bottom; };
    for (uint32_t i = 0; i < n; ++i)
        if (thick(i) < minThickness) heap.push({thick(i), i});
    size_t aliveCount = n;
    uint64_t folded = 0;
    auto kill = [&](uint32_t i) {
        alive[i] = 0;
        if (prev[i] != UINT32_MAX) next[prev[i]] = next[i];
        if (next[i] < n) prev[next[i]] = prev[i];
        --aliveCount;
    };
    auto requeue = [&](uint32_t i) {
        if (thick(i) < minThickness) heap.push({thick(i), i});
    };
    while (!heap.empty() && aliveCount > 1) {
        const auto [t, i] = heap.top();
        heap.pop();
        if (!alive[i] || thick(i) != t) continue;
        const uint32_t p = prev[i], q = next[i];
        ++folded;
        if (p == UINT32_MAX) {
            runs[q].bottom = runs[i].bottom;
            kill(i);
            requeue(q);
        } else if (q >= n) {
            runs[p].top = runs[i].top;
            kill(i);
            requeue(p);
        } else {
            const uint32_t mid = runs[i].bottom + t / 2;
            runs[p].top = mid;
            runs[q].bottom = mid;
            kill(i);
            if (runs[p].attr == runs[q].attr) {
                runs[p].top = runs[q].top;
                kill(q);
            } else {
                requeue(q);
            }
            requeue(p);
        }
    }
    std::vector<Run> kept;
    for (size_t i = 0; i < n; ++i)
        if (alive[i]) kept.push_back(runs[i]);
    runs.swap(kept);
    return folded;
}

struct ChunkOut {
    std::vector<uint32_t> attr, top, count;
    uint64_t folded = 0, quantised = 0, heightErrSum = 0;
    uint32_t heightErrMax = 0;
};

// --- measurement ---------------------------------------------------------------------

struct Accum {
    uint64_t changed = 0, unmatched = 0, matched = 0;
    double voxelErrSum = 0, sqErr = 0;
    uint32_t voxelErrMax = 0, valueErrMax = 0;
    void add(const Accum& o) {
        changed += o.changed;
        unmatched += o.unmatched;
        matched += o.matched;
        voxelErrSum += o.voxelErrSum;
        sqErr += o.sqErr;
        voxelErrMax = std::max(voxelErrMax, o.voxelErrMax);
        valueErrMax = std::max(valueErrMax, o.valueErrMax);
    }
};

// Sum and maximum over z in [z0, z1) of min(z − lo, hi − z), with lo (below z0) or hi
// (at or above z1) possibly absent.
void distanceSum(uint32_t z0, uint32_t z1, bool hasLo, int64_t lo, bool hasHi, int64_t hi, double& sum, uint32_t& mx) {
    auto series = [](int64_t first, int64_t n) { return double(n) * double(first) + double(n) * double(n - 1) / 2; };
    int64_t aEnd = z1;    // [z0, aEnd): distance z − lo
    if (hasLo && hasHi) aEnd = std::clamp<int64_t>((lo + hi) / 2 + 1, z0, z1);
    if (!hasLo) aEnd = z0;
    if (aEnd > z0) {
        sum += series(z0 - lo, aEnd - z0);
        mx = std::max<uint32_t>(mx, uint32_t(aEnd - 1 - lo));
    }
    if (aEnd < z1) {  // [aEnd, z1): distance hi − z, decreasing
        sum += series(hi - (int64_t(z1) - 1), int64_t(z1) - aEnd);
        mx = std::max<uint32_t>(mx, uint32_t(hi - aEnd));
    }
}

void compareColumn(std::span<const uint32_t> ra, std::span<const uint32_t> rt, std::span<const uint32_t> la,
                   std::span<const uint32_t> lt, Accum& acc) {
    size_t i = 0, j = 0;
    uint32_t z = 0;
    while (i < ra.size() && j < la.size()) {
        const uint32_t end = std::min(rt[i], lt[j]);
        if (ra[i] != la[j]) {
            const uint32_t n = end - z;
            const uint32_t diff = ra[i] > la[j] ? ra[i] - la[j] : la[j] - ra[i];
            acc.changed += n;
            acc.sqErr += double(n) * double(diff) * double(diff);
            acc.valueErrMax = std::max(acc.valueErrMax, diff);
            // Nearest input voxels holding the new value, outward from run i.
            bool hasLo = false, hasHi = false;
            int64_t lo = 0, hi = 0;
            for (size_t k = i; k-- > 0;)
                if (ra[k] == la[j]) {
                    hasLo = true;
                    lo = int64_t(rt[k]) - 1;
                    break;
                }
            for (size_t k = i + 1; k < ra.size(); ++k)
                if (ra[k] == la[j]) {
                    hasHi = true;
                    hi = rt[k - 1];
                    break;
                }
            if (hasLo || hasHi) {
                acc.matched += n;
                distanceSum(z, end, hasLo, lo, hasHi, hi, acc.voxelErrSum, acc.voxelErrMax);
            } else {
                acc.unmatched += n;
            }
        } else {
            acc.matched += end - z;
        }
        z = end;
        if (rt[i] == end) ++i;
        if (lt[j] == end) ++j;
    }
}

uint64_t nonEmptyRuns(const Sbr& s) {
    uint64_t n = 0;
    for (uint64_t c = 0; c < s.dims().columns(); ++c) {
        const auto t = s.tops(c);
        for (size_t r = 0; r < t.size(); ++r) n += t[r] > (r ? t[r - 1] : 0u);
    }
    return n;
}

uint64_t distinctValues(const Sbr& s) {
    std::vector<uint32_t> v = s.attrArray();
    std::sort(v.begin(), v.end());
    return uint64_t(std::unique(v.begin(), v.end()) - v.begin());
}

}  // namespace

Expected<LossyReport> compareSbr(const Sbr& ref, const Sbr& lossy, unsigned threads) {
    if (!(ref.dims() == lossy.dims()) || ref.type() != lossy.type())
        return Status(ErrorCode::kInvalidArgument, "SBRs to compare differ in dimensions or type");
    const uint64_t columns = ref.dims().columns();
    const uint64_t chunk = 4096, chunks = (columns + chunk - 1) / chunk;
    std::vector<Accum> parts(chunks);
    detail::parallelFor(chunks, threads, [&](uint64_t k) {
        for (uint64_t c = k * chunk; c < std::min(columns, (k + 1) * chunk); ++c)
            compareColumn(ref.attrs(c), ref.tops(c), lossy.attrs(c), lossy.tops(c), parts[k]);
    });
    Accum acc;
    for (const Accum& a : parts) acc.add(a);
    LossyReport r;
    r.voxels = ref.dims().voxels();
    r.changedVoxels = acc.changed;
    r.changedFraction = r.voxels ? double(acc.changed) / double(r.voxels) : 0;
    r.lossy = acc.changed > 0;
    r.maxVoxelError = acc.voxelErrMax;
    r.meanVoxelError = acc.matched ? acc.voxelErrSum / double(acc.matched) : 0;
    r.unmatchedVoxels = acc.unmatched;
    r.maxValueError = acc.valueErrMax;
    r.rmse = r.voxels ? std::sqrt(acc.sqErr / double(r.voxels)) : 0;
    const auto [mn, mx] = std::minmax_element(ref.attrArray().begin(), ref.attrArray().end());
    const double peak = *mx > *mn ? double(*mx - *mn) : double(attrMaxValue(ref.type()));
    r.psnr = r.rmse > 0 ? 20.0 * std::log10(peak / r.rmse) : std::numeric_limits<double>::infinity();
    r.runsBefore = nonEmptyRuns(ref);
    r.runsAfter = nonEmptyRuns(lossy);
    r.valuesBefore = distinctValues(ref);
    r.valuesAfter = distinctValues(lossy);
    return r;
}

Expected<Sbr> applyLossy(const Sbr& input, const LossyOptions& opt, LossyReport* report, unsigned threads) {
    const Dims dims = input.dims();
    const uint64_t columns = dims.columns();
    if (input.columnStarts().size() != columns + 1)
        return Status(ErrorCode::kInvalidArgument, "SBR is empty or inconsistent with its dimensions");
    try {
        ValueMap map;
        if (opt.attrTolerance) map = clusterValues(input, opt.attrTolerance, input.desc().nodata);
        const uint64_t chunk = 4096, chunks = (columns + chunk - 1) / chunk;
        std::vector<ChunkOut> parts(chunks);
        detail::parallelFor(chunks, threads, [&](uint64_t k) {
            ChunkOut& out = parts[k];
            std::vector<Run> runs;
            for (uint64_t c = k * chunk; c < std::min(columns, (k + 1) * chunk); ++c) {
                const auto a = input.attrs(c), t = input.tops(c);
                runs.clear();
                for (size_t r = 0; r < a.size(); ++r)
                    pushMerged(runs, {opt.attrTolerance ? map(a[r]) : a[r], r ? t[r - 1] : 0u, t[r]});
                if (opt.minThickness > 1) out.folded += foldThin(runs, opt.minThickness);
                if (opt.maxError) {
                    // Monotone: tops stay non-decreasing; closed runs stay, with zero thickness.
                    for (Run& r : runs) {
                        const uint32_t q = quantizeTop(r.top, opt.maxError, dims.d);
                        if (r.top < dims.d) {
                            const uint32_t e = q > r.top ? q - r.top : r.top - q;
                            ++out.quantised;
                            out.heightErrSum += e;
                            out.heightErrMax = std::max(out.heightErrMax, e);
                        }
                        r.top = q;
                    }
                }
                out.count.push_back(uint32_t(runs.size()));
                for (const Run& r : runs) {
                    out.attr.push_back(r.attr);
                    out.top.push_back(r.top);
                }
            }
        });
        std::vector<uint64_t> starts(columns + 1, 0);
        uint64_t total = 0, folded = 0, quantised = 0, heightErrSum = 0;
        uint32_t heightErrMax = 0;
        for (const ChunkOut& p : parts) {
            total += p.attr.size();
            folded += p.folded;
            quantised += p.quantised;
            heightErrSum += p.heightErrSum;
            heightErrMax = std::max(heightErrMax, p.heightErrMax);
        }
        std::vector<uint32_t> attrs, tops;
        attrs.reserve(total);
        tops.reserve(total);
        uint64_t c = 0;
        for (ChunkOut& p : parts) {
            for (uint32_t n : p.count) {
                starts[c + 1] = starts[c] + n;
                ++c;
            }
            attrs.insert(attrs.end(), p.attr.begin(), p.attr.end());
            tops.insert(tops.end(), p.top.begin(), p.top.end());
            p = ChunkOut();
        }
        QS_ASSIGN_OR_RETURN(Sbr out, Sbr::fromArrays(input.desc(), std::move(starts), std::move(attrs), std::move(tops),
                                                     /*allowEmptyRuns=*/true));
        if (report) {
            QS_ASSIGN_OR_RETURN(*report, compareSbr(input, out, threads));
            report->foldedRuns = folded;
            report->quantisedTops = quantised;
            report->maxHeightError = heightErrMax;
            report->meanHeightError = quantised ? double(heightErrSum) / double(quantised) : 0;
        }
        return out;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory in the lossy SBR transform");
    }
}

}  // namespace qs
