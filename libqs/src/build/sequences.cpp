// QuadStack construction, step 2: every column's attribute sequence gets an id (equal
// sequences, equal ids; exact comparison behind a hash), and the attribute values a
// palette index.
#include <algorithm>
#include <iterator>
#include <xxhash.h>

#include "internal.h"
#include "qs/detail/parallel.h"

namespace qs::build_detail {

std::vector<uint32_t> buildPalette(const Sbr& sbr, unsigned threads) {
    const auto& attrs = sbr.attrArray();
    if (sbr.type() != AttrType::kU32) {
        std::vector<uint8_t> seen(size_t(attrMaxValue(sbr.type())) + 1, 0);
        for (uint32_t a : attrs) seen[a] = 1;
        std::vector<uint32_t> palette;
        for (uint32_t v = 0; v < seen.size(); ++v)
            if (seen[v]) palette.push_back(v);
        return palette;
    }
    const size_t chunks = std::max<size_t>(1, std::min<size_t>(64, attrs.size() / 65536));
    std::vector<std::vector<uint32_t>> parts(chunks);
    detail::parallelFor(chunks, threads, [&](uint64_t c) {
        const size_t b = attrs.size() * c / chunks, e = attrs.size() * (c + 1) / chunks;
        parts[c].assign(attrs.begin() + b, attrs.begin() + e);
        std::sort(parts[c].begin(), parts[c].end());
        parts[c].erase(std::unique(parts[c].begin(), parts[c].end()), parts[c].end());
    });
    std::vector<uint32_t> palette;
    for (auto& p : parts) {
        std::vector<uint32_t> merged;
        std::set_union(palette.begin(), palette.end(), p.begin(), p.end(), std::back_inserter(merged));
        palette.swap(merged);
    }
    return palette;
}

void buildSequenceIds(const Sbr& sbr, unsigned threads, std::vector<uint32_t>& seqOfColumn,
                      std::vector<uint32_t>& representative) {
    const uint64_t columns = sbr.dims().columns();
    std::vector<uint64_t> hashes(columns);
    const uint64_t blocks = (columns + 4095) / 4096;
    detail::parallelFor(blocks, threads, [&](uint64_t b) {
        const uint64_t c1 = std::min(columns, (b + 1) * 4096);
        for (uint64_t c = b * 4096; c < c1; ++c) {
            const auto a = sbr.attrs(c);
            hashes[c] = XXH3_64bits(a.data(), a.size() * sizeof(uint32_t));
        }
    });
    seqOfColumn.resize(columns);
    representative.clear();
    // Open addressing over (hash -> sequence id), grown at 50% load.
    struct Slot {
        uint64_t hash;
        uint32_t id;  // UINT32_MAX: empty
    };
    std::vector<Slot> table(1024, Slot{0, UINT32_MAX});
    uint64_t mask = table.size() - 1;
    auto equal = [&](uint64_t c, uint32_t id) {
        const auto a = sbr.attrs(c), b = sbr.attrs(representative[id]);
        return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
    };
    auto insertSlot = [&](std::vector<Slot>& t, uint64_t msk, Slot s) {
        for (uint64_t i = s.hash & msk;; i = (i + 1) & msk)
            if (t[i].id == UINT32_MAX) {
                t[i] = s;
                return;
            }
    };
    uint64_t last = UINT64_MAX;
    for (uint64_t c = 0; c < columns; ++c) {
        const uint64_t h = hashes[c];
        if (c > 0 && h == last && equal(c, seqOfColumn[c - 1])) {  // runs of equal columns
            seqOfColumn[c] = seqOfColumn[c - 1];
            continue;
        }
        last = h;
        uint64_t i = h & mask;
        for (;; i = (i + 1) & mask) {
            if (table[i].id == UINT32_MAX) break;
            if (table[i].hash == h && equal(c, table[i].id)) break;
        }
        if (table[i].id != UINT32_MAX) {
            seqOfColumn[c] = table[i].id;
            continue;
        }
        const uint32_t id = uint32_t(representative.size());
        representative.push_back(uint32_t(c));
        seqOfColumn[c] = id;
        table[i] = {h, id};
        if (representative.size() * 2 > table.size()) {
            std::vector<Slot> grown(table.size() * 2, Slot{0, UINT32_MAX});
            const uint64_t gmask = grown.size() - 1;
            for (const Slot& s : table)
                if (s.id != UINT32_MAX) insertSlot(grown, gmask, s);
            table.swap(grown);
            mask = gmask;
        }
    }
}

}  // namespace qs::build_detail
