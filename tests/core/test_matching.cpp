// The 4-way matching of the bottom-up merge is optimal: compared against an exhaustive
// search over every chain of match points on thousands of small random sequences.
#include <gtest/gtest.h>

#include <random>

#include "qs/detail/matching.h"
#include "qs/layout.h"

namespace qs::detail {
namespace {

using Seqs = std::vector<std::vector<uint32_t>>;
using Point = std::array<uint32_t, 4>;

struct Best {
    uint32_t matches = 0;
    uint32_t gaps = UINT32_MAX;
};

// Exhaustive: every strictly increasing chain of tuples of equal terminal symbols.
void enumerate(const Seqs& s, std::vector<Point>& chain, Point start, Best& best) {
    std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
    const uint32_t gaps = countGaps(spans, chain);
    const uint32_t m = uint32_t(chain.size());
    if (m > best.matches || (m == best.matches && gaps < best.gaps)) best = {m, gaps};
    const size_t k = s.size();
    // Next match: any tuple >= start with equal non-wildcard symbols.
    Point p{};
    std::function<void(size_t)> rec = [&](size_t c) {
        if (c == k) {
            chain.push_back(p);
            Point next{};
            for (size_t i = 0; i < k; ++i) next[i] = p[i] + 1;
            enumerate(s, chain, next, best);
            chain.pop_back();
            return;
        }
        for (uint32_t i = start[c]; i < s[c].size(); ++i) {
            if (s[c][i] == layout::kWildcard) continue;
            if (c > 0 && s[c][i] != s[0][p[0]]) continue;
            p[c] = i;
            rec(c + 1);
        }
    };
    rec(0);
}

void checkValid(const Seqs& s, const Matching& m) {
    std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
    for (size_t j = 0; j < m.matches.size(); ++j)
        for (size_t c = 0; c < s.size(); ++c) {
            ASSERT_LT(m.matches[j][c], s[c].size());
            EXPECT_EQ(s[c][m.matches[j][c]], s[0][m.matches[j][0]]);
            EXPECT_NE(s[c][m.matches[j][c]], layout::kWildcard);
            if (j) {
                EXPECT_GT(m.matches[j][c], m.matches[j - 1][c]);
            }
        }
    EXPECT_EQ(m.gaps, countGaps(spans, m.matches));
}

Seqs randomSeqs(std::mt19937& rng, size_t k, uint32_t maxLen, uint32_t alphabet) {
    Seqs s(k);
    for (auto& q : s) {
        const uint32_t len = 1 + rng() % maxLen;
        for (uint32_t i = 0; i < len; ++i) {
            const uint32_t r = rng() % (alphabet + 1);
            q.push_back(r == alphabet ? layout::kWildcard : r);
        }
    }
    return s;
}

TEST(Matching, OptimalAgainstBruteForce) {
    std::mt19937 rng(12345);
    int nonTrivial = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const size_t k = trial % 3 == 0 ? 2 : 4;
        Seqs s = randomSeqs(rng, k, trial % 5 == 0 ? 7 : 5, 2 + trial % 3);
        std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
        Matching m = matchSequences(spans);
        ASSERT_TRUE(m.exact);
        checkValid(s, m);
        Best best;
        std::vector<Point> chain;
        enumerate(s, chain, Point{}, best);
        ASSERT_EQ(m.matches.size(), best.matches) << "trial " << trial;
        ASSERT_EQ(m.gaps, best.gaps) << "trial " << trial;
        nonTrivial += best.matches > 1;
    }
    EXPECT_GT(nonTrivial, 200);  // the test exercises real choices
}

TEST(Matching, HeuristicIsValidAndNotBetterThanOptimal) {
    std::mt19937 rng(777);
    MatchOptions forceHeuristic;
    forceHeuristic.exactMaxMatchPoints = 0;
    int heuristicUsed = 0;
    for (int trial = 0; trial < 1000; ++trial) {
        Seqs s = randomSeqs(rng, 4, 6, 3);
        std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
        Matching h = matchSequences(spans, forceHeuristic);
        Matching e = matchSequences(spans);
        checkValid(s, h);
        EXPECT_LE(h.matches.size(), e.matches.size());
        heuristicUsed += !h.exact;
    }
    EXPECT_GT(heuristicUsed, 200);  // trimming alone solves some; the rest reach the heuristic
}

TEST(Matching, LongSequencesTakeThePolynomialPath) {
    // 4 sequences of 400 symbols over 2 values: 200^4 match points would explode.
    Seqs s(4);
    for (size_t c = 0; c < 4; ++c)
        for (uint32_t i = 0; i < 400; ++i) s[c].push_back((i + c) % 2);
    std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
    Matching m = matchSequences(spans);
    EXPECT_FALSE(m.exact);
    checkValid(s, m);
    EXPECT_GE(m.matches.size(), 390u);
}

TEST(Matching, WildcardsNeverMatchAndEmptyGivesNothing) {
    const uint32_t W = layout::kWildcard;
    Seqs s{{W, 1, W}, {W, 1}, {1, W}, {W, W, 1}};
    std::vector<std::span<const uint32_t>> spans(s.begin(), s.end());
    Matching m = matchSequences(spans);
    ASSERT_EQ(m.matches.size(), 1u);
    Seqs e{{W}, {W}};
    std::vector<std::span<const uint32_t>> es(e.begin(), e.end());
    EXPECT_TRUE(matchSequences(es).matches.empty());
}

}  // namespace
}  // namespace qs::detail
