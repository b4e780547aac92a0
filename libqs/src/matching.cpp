// Matching of attribute sequences for the bottom-up merge (paper §5.3, §5.5).
#include "qs/detail/matching.h"

#include <algorithm>
#include <unordered_map>

#include "qs/layout.h"

namespace qs::detail {

namespace {

using Point = std::array<uint32_t, 4>;

bool gapBetween(const Point& q, const Point& p, size_t k) {
    for (size_t c = 0; c < k; ++c)
        if (p[c] - q[c] > 1) return true;
    return false;
}

// Score: more matches first, then fewer gaps.
struct Score {
    uint32_t matches = 0;
    uint32_t gaps = 0;
    bool better(const Score& o) const { return matches != o.matches ? matches > o.matches : gaps < o.gaps; }
};

Matching exactMatch(std::span<const std::span<const uint32_t>> seqs, const std::vector<Point>& points) {
    const size_t k = seqs.size();
    const size_t n = points.size();
    std::vector<Score> best(n);
    std::vector<int64_t> prev(n, -1);
    for (size_t i = 0; i < n; ++i) {
        const Point& p = points[i];
        bool lead = false;
        for (size_t c = 0; c < k; ++c) lead |= p[c] > 0;
        best[i] = {1, lead ? 1u : 0u};
        // Points are sorted by the first coordinate, so only earlier ones can precede.
        for (size_t j = 0; j < i; ++j) {
            const Point& q = points[j];
            bool dominated = true;
            for (size_t c = 0; c < k && dominated; ++c) dominated = q[c] < p[c];
            if (!dominated) continue;
            Score s{best[j].matches + 1, best[j].gaps + (gapBetween(q, p, k) ? 1u : 0u)};
            if (s.better(best[i])) {
                best[i] = s;
                prev[i] = int64_t(j);
            }
        }
    }
    Matching result;
    Score top{0, 0};
    int64_t end = -1;
    for (size_t i = 0; i < n; ++i) {
        bool trail = false;
        for (size_t c = 0; c < k; ++c) trail |= points[i][c] + 1 < seqs[c].size();
        Score s{best[i].matches, best[i].gaps + (trail ? 1u : 0u)};
        if (end < 0 || s.better(top)) {
            top = s;
            end = int64_t(i);
        }
    }
    for (int64_t i = end; i >= 0; i = prev[size_t(i)]) result.matches.push_back(points[size_t(i)]);
    std::reverse(result.matches.begin(), result.matches.end());
    result.gaps = top.gaps;
    result.exact = true;
    return result;
}

// LCS of a (positions into the consensus) and b, wildcards never matching.
// Returns pairs (index in a, index in b).
std::vector<std::pair<uint32_t, uint32_t>> lcsPairs(std::span<const uint32_t> a, std::span<const uint32_t> b) {
    std::vector<std::pair<uint32_t, uint32_t>> out;
    // A common prefix is matched as the full table's walk would match it (an equal first
    // pair always starts a longest common subsequence, and the walk takes it first).
    size_t p = 0;
    while (p < a.size() && p < b.size() && a[p] == b[p] && a[p] != layout::kWildcard) out.emplace_back(uint32_t(p), uint32_t(p)), ++p;
    const size_t n = a.size() - p, m = b.size() - p;
    a = a.subspan(p), b = b.subspan(p);
    if (n == 0 || m == 0) return out;
    thread_local std::vector<uint32_t> dp;
    dp.assign((n + 1) * (m + 1), 0);
    auto at = [&](size_t i, size_t j) -> uint32_t& { return dp[i * (m + 1) + j]; };
    for (size_t i = n; i-- > 0;)
        for (size_t j = m; j-- > 0;) {
            if (a[i] == b[j] && a[i] != layout::kWildcard)
                at(i, j) = at(i + 1, j + 1) + 1;
            else
                at(i, j) = std::max(at(i + 1, j), at(i, j + 1));
        }
    size_t i = 0, j = 0;
    while (i < n && j < m) {
        if (a[i] == b[j] && a[i] != layout::kWildcard && at(i, j) == at(i + 1, j + 1) + 1) {
            out.emplace_back(uint32_t(i + p), uint32_t(j + p));
            ++i, ++j;
        } else if (at(i + 1, j) >= at(i, j + 1)) {
            ++i;
        } else {
            ++j;
        }
    }
    return out;
}

Matching heuristicMatch(std::span<const std::span<const uint32_t>> seqs) {
    const size_t k = seqs.size();
    // Consensus: symbols with their positions in the sequences processed so far.
    std::vector<uint32_t> symbols(seqs[0].begin(), seqs[0].end());
    std::vector<Point> positions(symbols.size());
    for (uint32_t i = 0; i < symbols.size(); ++i) positions[i][0] = i;
    for (size_t c = 1; c < k; ++c) {
        auto pairs = lcsPairs(symbols, seqs[c]);
        std::vector<uint32_t> nextSymbols;
        std::vector<Point> nextPositions;
        for (auto [i, j] : pairs) {
            nextSymbols.push_back(symbols[i]);
            Point p = positions[i];
            p[c] = j;
            nextPositions.push_back(p);
        }
        symbols.swap(nextSymbols);
        positions.swap(nextPositions);
    }
    Matching result;
    for (size_t i = 0; i < symbols.size(); ++i)
        if (symbols[i] != layout::kWildcard) result.matches.push_back(positions[i]);
    result.gaps = countGaps(seqs, result.matches);
    result.exact = false;
    return result;
}

}  // namespace

uint32_t countGaps(std::span<const std::span<const uint32_t>> seqs, const std::vector<Point>& matches) {
    const size_t k = seqs.size();
    uint32_t gaps = 0;
    Point prev{};
    for (size_t j = 0; j <= matches.size(); ++j) {
        bool gap = false;
        for (size_t c = 0; c < k; ++c) {
            const uint32_t lo = j == 0 ? 0 : prev[c] + 1;
            const uint32_t hi = j == matches.size() ? uint32_t(seqs[c].size()) : matches[j][c];
            gap |= hi > lo;
        }
        gaps += gap ? 1 : 0;
        if (j < matches.size()) prev = matches[j];
    }
    return gaps;
}

namespace {

// The matching of the middle part (after trimming), positions relative to the spans.
Matching matchCore(std::span<const std::span<const uint32_t>> seqs, const MatchOptions& options) {
    const size_t k = seqs.size();
    Matching empty;
    size_t maxLen = 0;
    for (auto s : seqs) {
        if (s.empty()) {
            empty.gaps = countGaps(seqs, empty.matches);
            return empty;
        }
        maxLen = std::max(maxLen, s.size());
    }
    // Occurrences of every terminal symbol of seqs[0] in each sequence.
    std::unordered_map<uint32_t, std::array<std::vector<uint32_t>, 4>> occ;
    for (size_t c = 0; c < k; ++c)
        for (uint32_t i = 0; i < seqs[c].size(); ++i) {
            const uint32_t s = seqs[c][i];
            if (s == layout::kWildcard) continue;
            if (c > 0 && !occ.count(s)) continue;
            occ[s][c].push_back(i);
        }
    uint64_t pointCount = 0;
    for (auto& [sym, lists] : occ) {
        uint64_t prod = 1;
        for (size_t c = 0; c < k; ++c) prod *= lists[c].size();
        pointCount += prod;
        if (pointCount > options.exactMaxMatchPoints) break;
    }
    if (pointCount > options.exactMaxMatchPoints || maxLen > options.exactMaxLength) return heuristicMatch(seqs);
    if (pointCount == 0) {
        empty.gaps = countGaps(seqs, empty.matches);
        return empty;
    }
    std::vector<Point> points;
    points.reserve(pointCount);
    for (auto& [sym, lists] : occ) {
        bool any = true;
        for (size_t c = 0; c < k; ++c) any &= !lists[c].empty();
        if (!any) continue;
        std::array<size_t, 4> idx{};
        for (;;) {
            Point p{};
            for (size_t c = 0; c < k; ++c) p[c] = lists[c][idx[c]];
            points.push_back(p);
            size_t c = 0;
            while (c < k && ++idx[c] == lists[c].size()) idx[c++] = 0;
            if (c == k) break;
        }
    }
    std::sort(points.begin(), points.end());
    return exactMatch(seqs, points);
}

}  // namespace

Matching matchSequences(std::span<const std::span<const uint32_t>> seqs, const MatchOptions& options) {
    const size_t k = seqs.size();
    if (k == 0) return {};
    // A terminal that opens (or closes) every sequence belongs to an optimal matching
    // and costs no gap: match common prefixes and suffixes directly, search the middle.
    size_t minLen = SIZE_MAX;
    for (auto s : seqs) minLen = std::min(minLen, s.size());
    auto sameAt = [&](auto pos) {
        const uint32_t a = seqs[0][pos(0)];
        if (a == layout::kWildcard) return false;
        for (size_t c = 1; c < k; ++c)
            if (seqs[c][pos(c)] != a) return false;
        return true;
    };
    size_t prefix = 0;
    while (prefix < minLen && sameAt([&](size_t) { return prefix; })) ++prefix;
    size_t suffix = 0;
    while (prefix + suffix < minLen && sameAt([&](size_t c) { return seqs[c].size() - 1 - suffix; })) ++suffix;
    std::array<std::span<const uint32_t>, 4> middle;
    for (size_t c = 0; c < k; ++c) middle[c] = seqs[c].subspan(prefix, seqs[c].size() - prefix - suffix);
    Matching core = matchCore(std::span(middle.data(), k), options);
    Matching result;
    result.exact = core.exact;
    for (size_t i = 0; i < prefix; ++i) {
        Point p{};
        for (size_t c = 0; c < k; ++c) p[c] = uint32_t(i);
        result.matches.push_back(p);
    }
    for (Point p : core.matches) {
        for (size_t c = 0; c < k; ++c) p[c] += uint32_t(prefix);
        result.matches.push_back(p);
    }
    for (size_t i = suffix; i-- > 0;) {
        Point p{};
        for (size_t c = 0; c < k; ++c) p[c] = uint32_t(seqs[c].size() - 1 - i);
        result.matches.push_back(p);
    }
    result.gaps = core.gaps;
    return result;
}

}  // namespace qs::detail

namespace qs::detail {

Supersequence supersequence(std::span<const std::span<const uint32_t>> seqs) {
    const size_t k = seqs.size();
    Supersequence out;
    if (k == 0) return out;
    std::array<size_t, 4> order{0, 1, 2, 3};
    std::stable_sort(order.begin(), order.begin() + k,
                     [&](size_t a, size_t b) { return seqs[a].size() > seqs[b].size(); });
    out.symbols.assign(seqs[order[0]].begin(), seqs[order[0]].end());
    out.map[order[0]].resize(out.symbols.size());
    for (uint32_t i = 0; i < out.symbols.size(); ++i) out.map[order[0]][i] = i;
    for (size_t n = 1; n < k; ++n) {
        const size_t c = order[n];
        const auto pairs = lcsPairs(out.symbols, seqs[c]);
        std::vector<uint32_t> merged, fromOld(out.symbols.size()), fromNew(seqs[c].size());
        size_t i = 0, j = 0;
        auto flush = [&](size_t iEnd, size_t jEnd) {  // unmatched: the old ones first
            for (; i < iEnd; ++i) {
                fromOld[i] = uint32_t(merged.size());
                merged.push_back(out.symbols[i]);
            }
            for (; j < jEnd; ++j) {
                fromNew[j] = uint32_t(merged.size());
                merged.push_back(seqs[c][j]);
            }
        };
        for (auto [pi, pj] : pairs) {
            flush(pi, pj);
            fromOld[i++] = fromNew[j++] = uint32_t(merged.size());
            merged.push_back(out.symbols[pi]);
        }
        flush(out.symbols.size(), seqs[c].size());
        for (size_t done = 0; done < n; ++done)
            for (uint32_t& m : out.map[order[done]]) m = fromOld[m];
        out.map[c] = std::move(fromNew);
        out.symbols = std::move(merged);
    }
    return out;
}

}  // namespace qs::detail
