// QuadStack — tiled build: one file from independently built xy tiles.
//
// The volume's columns are cut into the rectangles of the implicit quadtree's nodes at
// one depth k (the tiles: at most `tile` columns a side; exactly tile × tile when w and
// h are tile · 2^k). Each tile's QuadStack is built on its own, from its own voxels, by
// the ordinary builder (any thread, process or machine), and serialised as a small .qs
// file of the tile: that is the unit that travels between workers and the assembler.
// The assembler lays the file out as format-spec §5 allows: the k levels above the tiles
// breadth-first (nodes without intervals: nothing is merged across tiles), the tile
// roots last among them, then each tile's subtree as one contiguous, relocated block,
// and the heightfield records and payloads tile after tile. The palette is the union of
// the tiles'. The result is an ordinary .qs that every reader uses unchanged, and its
// bytes depend only on the input and the options: not on how many threads, processes or
// machines built the tiles, nor in which order they arrived.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "qs/quadstack.h"
#include "qs/status.h"
#include "qs/stream.h"

namespace qs {

struct TileGrid {
    Dims dims;
    uint32_t depth = 0;                // k: tiles are the nodes at this depth
    std::vector<layout::Rect> tiles;   // breadth-first order (the order of the file)
    uint64_t upperNodes = 0;           // nodes above the tiles (depths 0 .. k-1)
};

// The tiles of a w × h plane for a tile size (a power of two, at least 16): the
// shallowest depth at which every node rectangle is at most `tile` columns a side.
Expected<TileGrid> tileGrid(const Dims& dims, uint32_t tile);

// Builds one tile from its voxels (tile.w × tile.h × d, x fastest) and returns the bytes
// of the tile's .qs (no mipmaps, no optional sections). Deterministic.
Expected<std::vector<uint8_t>> buildTile(const VolumeView& voxels, const BuildOptions& options = {});
// The same from the tile's SBR.
Expected<std::vector<uint8_t>> buildTile(const Sbr& sbr, const BuildOptions& options = {});

// Assembles a QuadStack from the tiles' bytes. Tiles may be added in any order; each
// must be the buildTile() output for grid.tiles[i] (dims and type are checked).
class TileAssembler {
public:
    TileAssembler(const VolumeDesc& desc, TileGrid grid);
    const TileGrid& grid() const { return mGrid; }
    // Takes tile i's bytes (parsed and checked; checksums verified).
    Status add(uint64_t i, std::vector<uint8_t> bytes);
    // Every tile added: the assembled QuadStack (its tiles' bytes are released tile by
    // tile as they are copied).
    Expected<QuadStack> finish();

private:
    VolumeDesc mDesc;
    TileGrid mGrid;
    std::vector<std::vector<uint8_t>> mTiles;
};

struct TiledBuildOptions {
    uint32_t tile = 1024;
    BuildOptions build;      // per tile; build.threads are the threads inside one tile
    unsigned workers = 1;    // tiles built at once (each with build.threads)
    ProgressFn progress;     // tiles done of the tile count
};

// The voxels of one tile: fills `out` (rect.w × rect.h × d values, x fastest) for tile
// rectangle `rect`. Called from up to `workers` threads at once.
using TileReader = std::function<Status(const layout::Rect& rect, void* out)>;

// Builds every tile (`workers` at a time) and assembles them. Memory: per worker one
// tile's voxels and its build, plus the assembled core sections.
Expected<QuadStack> buildTiled(const VolumeDesc& desc, const TileReader& reader, const TiledBuildOptions& options);

}  // namespace qs
