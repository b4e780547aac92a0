// QuadStack converters — one interface over every volume representation the benchmark
// compares (docs/ARCHITECTURE.md §7): QuadStack itself and the baselines a user would pick instead.
//
//   name        what it is                                            random access
//   dense       the grid in its native type (u8/u16/u32)              yes
//   sbr         per-column runs with a column offset table (§4)        yes
//   octree      pointerless octree, homogeneous nodes collapsed,       yes
//               leaves of small bricks where that is smaller
//   gigavoxels  GigaVoxels-style octree: node tiles, pool of 8³ bricks    yes
//   block444    4×4×4 block codec after Guthe & Goesele 2016           yes (per block)
//   openvdb     OpenVDB Int32Grid, pruned                              yes
//   netcdf4     NetCDF-4 (HDF5) variable, chunked, deflate (netcdf-c)  yes (per chunk)
//   zstd        zstd level 19 of the dense volume                      no (archival floor)
//   xz          xz -9 (liblzma) of the dense volume                    no (archival floor)
//   quadstack   libqs (§5)                                             yes
//
// Every representation is lossless: decode() gives back the input bit for bit.
//
// A representation is built from a dense volume (build() times it), reports its size in
// memory and as a file, writes that file atomically (save) and reads it back with full
// validation (load / readRepresentation), answers point samples and decodes boxes, and —
// dense, octree, gigavoxels, block444 and quadstack — ray casts images (render()) with the image
// formation of qs/render.h: same camera, transfer function and integration, so images of
// different representations of one volume can be compared pixel for pixel.
//
// Thread safety: the const queries may be called from several threads at once.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qs/io.h"
#include "qs/quadstack.h"
#include "qs/render.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::convert {

// "netcdf4": how the NetCDF-4 variable is chunked, compressed and cached.
struct NetcdfBaselineOptions {
    uint32_t chunkXY = 64;          // chunk side along x and y (clipped to the grid)
    uint32_t chunkZ = 0;            // chunk length along z; 0: whole columns (as national models ship)
    int deflateLevel = 9;           // zlib level 1..9 (0: no deflate); shuffle for 2- and 4-byte values
    int64_t chunkCacheBytes = -1;   // netcdf-c's per-variable chunk cache; -1: netcdf-c's default
                                    // (nc_get_chunk_cache), 0: none, every query decompresses a chunk
};

struct RepresentationOptions {
    unsigned threads = 0;       // worker threads of builds and box decodes (0: all cores; OpenVDB's
                                // own tools run on TBB's default arena)
    BuildOptions quadstack;     // "quadstack": build options (its threads field is replaced by `threads`)
    // "quadstack": how its file stores it (qs::WriteOptions::Storage): compact, as `qs convert`
    // writes by default, or mapped (the in-memory arrays verbatim).
    WriteOptions::Storage quadstackStorage = WriteOptions::Storage::kCompact;
    // "quadstack": its ray caster's decoded copies and shown extent (threads: `threads`).
    RendererOptions quadstackRenderer;
    int zstdLevel = 19;         // "zstd": compression level
    uint32_t xzPreset = 9;      // "xz": liblzma preset (0..9)
    NetcdfBaselineOptions netcdf;  // "netcdf4"
};

class Representation {
public:
    virtual ~Representation() = default;
    Representation(const Representation&) = delete;
    Representation& operator=(const Representation&) = delete;

    // The factory name ("octree").
    std::string_view name() const { return mName; }
    // The represented volume (dims, type, nodata); meaningful once built or loaded.
    const VolumeDesc& desc() const { return mDesc; }
    const Dims& dims() const { return mDesc.dims; }
    bool hasData() const { return mHasData; }

    // --- Build -------------------------------------------------------------------
    // Builds from a dense volume, replacing any previous content, and measures the wall
    // time of the build (seconds, steady clock). Fails with kInvalidArgument on bad dims
    // and with kLimitExceeded / kUnsupported where a representation cannot hold the data.
    Status build(const VolumeView& volume);
    // Wall time of the last successful build() in seconds; 0 after load().
    double buildSeconds() const { return mBuildSeconds; }

    // --- Size --------------------------------------------------------------------
    // Bytes the representation occupies in memory while it answers queries (its arrays;
    // OpenVDB: Grid::memUsage()).
    virtual uint64_t memoryBytes() const = 0;
    // The bytes of its file (what save() writes). Deterministic for a given content,
    // except for OpenVDB, whose files carry a random UUID.
    virtual Expected<std::vector<uint8_t>> serialize() const = 0;
    // Size of the file in bytes (= serialize().size()).
    virtual Expected<uint64_t> fileBytes() const;
    // Writes the file atomically (qs::writeFileAtomic): a failed save leaves any older
    // file at `path` intact.
    Status save(const std::string& path) const;

    // --- Load --------------------------------------------------------------------
    // Replaces the content by the file in `bytes`, validating it completely first:
    // after a successful load every query stays within the representation's arrays.
    // Errors: kBadMagic (another kind of file), kUnsupportedVersion, kTruncated,
    // kChecksumMismatch, kCorrupt, kLimitExceeded. On error the previous content is kept.
    Status load(std::span<const uint8_t> bytes);
    // load() from a file (QuadStack maps it instead of reading it).
    Status loadFile(const std::string& path);

    // --- Queries -----------------------------------------------------------------
    // Whether point queries are offered (false for the archival zstd / xz).
    virtual bool supportsRandomAccess() const = 0;
    // Value of voxel (x, y, z) (voxel indices). Preconditions: hasData() and the voxel
    // inside dims(). Where supportsRandomAccess() is false this is correct but costs a
    // decompression of the stream up to the voxel.
    virtual uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const = 0;
    // Checked point sample: kUnsupported where supportsRandomAccess() is false,
    // kOutOfRange outside the volume, kInvalidArgument without data.
    Expected<uint32_t> sample(uint32_t x, uint32_t y, uint32_t z) const;

    // Dense decode of `box` (voxel indices, must lie inside dims() and be non-empty)
    // into `out`, x fastest within the box, in the volume's type; `outBytes` must be
    // box.dims().voxels() * attrBytes(type) exactly.
    Status decodeBoxInto(const Box& box, void* out, size_t outBytes) const;
    Expected<Volume> decodeBox(const Box& box) const;
    Expected<Volume> decode() const;

    // --- Rendering (qs/render.h) -----------------------------------------------------
    // Whether render() is offered: dense (3D DDA, Amanatides–Woo), octree (top-down
    // traversal, homogeneous nodes in one step), gigavoxels (the same descent, a voxel
    // DDA through each 8³ brick), block444 (DDA over blocks, constant
    // blocks in one step) and quadstack (libqs's QuadStackRenderer).
    virtual bool supportsRendering() const { return false; }
    struct RenderResult {
        Image image;
        double seconds = 0;  // wall time of the frame (steady clock), per-frame setup included
    };
    // Ray casts one frame of settings.width × settings.height pixels with its camera,
    // mode (surface / composite), transfer function (by attribute value), clip box,
    // background and threads (0: all cores), and times it. Errors: kInvalidArgument
    // without data or for bad settings (checkRenderSettings), kUnsupported where
    // supportsRendering() is false. Thread safe like the queries.
    Expected<RenderResult> render(const RenderSettings& settings) const;
    // Bytes held while rendering: memoryBytes() plus acceleration data a ray caster adds
    // (quadstack: mipmaps it had to build because the file had none).
    virtual uint64_t renderMemoryBytes() const { return memoryBytes(); }

protected:
    Representation(std::string name, const RepresentationOptions& options)
        : mName(std::move(name)), mOptions(options) {}

    const RepresentationOptions& options() const { return mOptions; }

    // Implementations: build from a volume with valid dims. desc() is not yet updated.
    virtual Status doBuild(const VolumeView& volume) = 0;
    // Parse and validate a file; on success fill `desc` and take the content.
    virtual Status doLoad(std::span<const uint8_t> bytes, VolumeDesc& desc) = 0;
    // Default: read the file into memory and doLoad() it.
    virtual Status doLoadFile(const std::string& path, VolumeDesc& desc);
    // Decode a box already checked against dims() and the output size.
    virtual Status doDecodeBox(const Box& box, void* out) const = 0;
    // Render a frame with settings already checked against dims(). Default: kUnsupported.
    virtual Status doRender(const RenderSettings& settings, Image& out) const;

private:
    std::string mName;
    RepresentationOptions mOptions;
    VolumeDesc mDesc;
    bool mHasData = false;
    double mBuildSeconds = 0;
};

// Names accepted by makeRepresentation, in the order of the benchmark table.
std::span<const std::string_view> representationNames();

// A new, empty representation by name; kNotFound (listing the names) for an unknown one.
Expected<std::unique_ptr<Representation>> makeRepresentation(std::string_view name,
                                                             const RepresentationOptions& options = {});

// Name of the representation whose file starts with `head` (the first 16 bytes or
// more): "quadstack" (.qs), "openvdb" (.vdb) or a baseline's name (the common baseline
// header, see converters/baselines/baseline_file.h); kBadMagic when none matches.
Expected<std::string> identifyRepresentation(std::span<const uint8_t> head);

// Opens any file written by Representation::save(): identifies it by its first bytes,
// creates the representation and loads it (validated).
Expected<std::unique_ptr<Representation>> readRepresentation(const std::string& path,
                                                             const RepresentationOptions& options = {});

}  // namespace qs::convert
