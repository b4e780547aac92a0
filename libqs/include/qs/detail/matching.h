// QuadStack — matching of the children's attribute sequences (paper §5.3, Alg. 1).
//
// Given the gstacks of a node's 2 or 4 children as attribute sequences, find the
// common subsequence of terminal attributes that moves the most terminal intervals up
// into the parent; among those, the one that leaves the fewest wildcard gaps in the
// parent (fewer intervals and heightfields). Wildcards never match.
//
// The exact path is a longest-chain dynamic programme over the match points (tuples of
// positions holding the same attribute in every sequence), sorted by the first
// coordinate: each state is keyed by the positions of all sequences, not by window
// lengths (which collide), and its cost is O(P^2) for P match points. Layered data has
// P ≈ m; when P or m exceed the limits, a polynomial heuristic (progressive pairwise
// LCS, O(k · m^2)) is used instead and the result is flagged. Common prefixes and
// suffixes are matched first: a terminal that opens every sequence is in an optimal
// matching and adds no gap, so only the differing middle is searched.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace qs::detail {

struct MatchOptions {
    uint32_t exactMaxMatchPoints = 512;
    uint32_t exactMaxLength = 48;
};

struct Matching {
    // matches[j][c]: position in sequence c of the j-th matched attribute (increasing).
    std::vector<std::array<uint32_t, 4>> matches;
    uint32_t gaps = 0;   // wildcard intervals the parent gets
    bool exact = true;   // false when the heuristic path was taken
};

// seqs.size() in [1, 4]; symbols are attribute ids, kWildcard (0xFFFFFFFF) never matches.
Matching matchSequences(std::span<const std::span<const uint32_t>> seqs, const MatchOptions& options = {});

// Number of gaps (wildcards in the parent) left by a matching: positions before,
// between and after the matches where at least one sequence has unmatched symbols.
uint32_t countGaps(std::span<const std::span<const uint32_t>> seqs,
                   const std::vector<std::array<uint32_t, 4>>& matches);

}  // namespace qs::detail

namespace qs::detail {

// A common supersequence of k terminal-only sequences (the dual of the matching: every
// symbol of every sequence is kept) and, per sequence, where each of its symbols lands.
struct Supersequence {
    std::vector<uint32_t> symbols;
    std::array<std::vector<uint32_t>, 4> map;  // map[c][i]: index in symbols of seqs[c][i]
};

// Progressive pairwise merging along LCS alignments (the longest sequence first):
// polynomial, not always the shortest common supersequence.
Supersequence supersequence(std::span<const std::span<const uint32_t>> seqs);

}  // namespace qs::detail
