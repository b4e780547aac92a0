// QuadStack — streaming decode: volumes of any size in bounded memory.
//
// A full decode of a large file does not fit memory, and one that fits is slow when it
// writes voxel by voxel down each column. The decoder here works on xy tiles of the
// requested box: one walk of the tree per tile decodes the heightfields of the nodes on
// the tile's paths over the tile only, turns every column into its runs, and writes the
// runs plane by plane into the x-fastest output (sequential stores). Callers that need
// the whole volume take it band by band (rows of y), each band a bounded buffer.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "qs/quadstack.h"
#include "qs/source.h"
#include "qs/status.h"

namespace qs {

// Progress of long work: `done` of `total` units (voxels, columns, tiles; the caller
// knows which). Library code never prints; a tool renders these calls. Never called
// concurrently (calls from worker threads are serialised by a lock).
using ProgressFn = std::function<void(uint64_t done, uint64_t total)>;

// Default limit on the bytes of a dense volume that the in-memory decode APIs allocate
// (QuadStack::decode and decodeBox through decodeChecked, the Python decode()): a file
// of a few hundred bytes can declare terabytes. Above it they fail with
// kLimitExceeded naming the size they would need; a caller raises the limit explicitly
// or streams (decodeBands).
inline constexpr uint64_t kDefaultDecodeLimitBytes = uint64_t(2) << 30;

// Dense decode of `box` into `out` (x fastest within the box, box.dims().voxels() values
// of q.type()), parallel over xy tiles. The fast path of QuadStack::decodeBoxInto.
Status decodeBoxTiled(const QuadStack& q, const Box& box, void* out, size_t outBytes, unsigned threads = 0);

// Like QuadStack::decodeBox, but refuses (kLimitExceeded, with the size needed) when the
// result would exceed maxBytes.
Expected<Volume> decodeChecked(const QuadStack& q, const Box& box, uint64_t maxBytes = kDefaultDecodeLimitBytes,
                               unsigned threads = 0);

struct StreamDecodeOptions {
    unsigned threads = 0;
    // Bytes of one band (rows [y0, y1) × the box's x and z extent); at least one row.
    uint64_t bandBytes = uint64_t(64) << 20;
    ProgressFn progress;  // voxels decoded of the box's voxels
};

// Decodes `box` band by band, bottom rows first: sink(band, data) receives each band's
// box and its voxels (x fastest, then y, then z, within the band). A sink error stops
// the decode and is returned. Memory: one band plus per-thread tile scratch.
using BandSink = std::function<Status(const Box& band, const void* data)>;
Status decodeBands(const QuadStack& q, const Box& box, const StreamDecodeOptions& options, const BandSink& sink);

// The SBR of a QuadStack (every column's runs), straight from the tree: no dense
// volume. Re-encoding a .qs with other options builds from it.
Expected<Sbr> extractSbr(const QuadStack& q, unsigned threads = 0, const ProgressFn& progress = {});

// A SlabSource over a QuadStack: z-slabs decoded on demand with decodeBoxTiled.
class QuadStackSlabSource final : public SlabSource {
public:
    explicit QuadStackSlabSource(std::shared_ptr<const QuadStack> q, unsigned threads = 0)
        : mQs(std::move(q)), mThreads(threads) {}
    const VolumeDesc& desc() const override { return mQs->desc(); }
    Status read(uint32_t z0, uint32_t nz, void* out) override;

private:
    std::shared_ptr<const QuadStack> mQs;
    unsigned mThreads;
};

}  // namespace qs
