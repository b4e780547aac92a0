// QuadStack converters — the B-rep baseline of rendering: the shown units' boundary as an
// exact voxel-face triangle mesh, traced by Embree (libembree 3) in surface mode.
//
// The mesh: for every shown voxel inside the clip box (qs/render.h: visible, opacity > 0),
// each of its six faces whose neighbour is not shown or lies outside the clip box becomes
// two triangles on the voxel's boundary, with lattice vertices shared between faces (so
// the mesh is watertight) and per triangle the voxel's value and the face's axis. Faces
// between two shown voxels are never the first hit of a ray from outside and are left out.
// Embree builds its BVH over the mesh (robust intersection, so rays never slip between
// triangles that share an edge).
//
// An image then differs from the voxel ray casters' only by Embree's float arithmetic on
// the same planes: the same faces are hit with the same colour and shading and depths
// differ by rounding (the tests check them within one voxel). The eye must be outside
// the shown voxels (inside one, the voxel ray casters see the voxel itself at distance 0).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "qs/render.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::convert {

class EmbreeScene {
public:
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    // Builds the mesh of `volume` for the values `tf` shows, inside `clip` (default the
    // whole volume), and Embree's BVH over it; threads 0: Embree's default (all cores).
    // kInvalidArgument for a bad clip box, kLimitExceeded beyond 2^32 vertices or
    // triangles, kUnsupported when Embree cannot start or build.
    static Expected<std::unique_ptr<EmbreeScene>> build(const VolumeView& volume, const TransferFunction& tf,
                                                        const std::optional<Box>& clip, unsigned threads = 0);

    // Traces one frame in surface mode (checkRenderSettings first). The settings must
    // show the same values and use the same clip box as the build (colours may change):
    // kInvalidArgument otherwise, kUnsupported for composite mode.
    Expected<Image> render(const RenderSettings& settings) const;
    // Whether settings show the values and use the clip box the mesh was built for
    // (ok), or why not (kInvalidArgument); render() checks it first.
    Status matches(const RenderSettings& settings) const;

    uint64_t triangleCount() const { return mTriangles; }
    uint64_t vertexCount() const { return mVertices; }
    // The mesh buffers (vertices, indices, per-triangle attributes) plus the memory
    // Embree reports allocating for its scene (BVH).
    uint64_t memoryBytes() const;
    double buildSeconds() const { return mBuildSeconds; }

private:
    EmbreeScene() = default;
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    uint64_t mTriangles = 0, mVertices = 0;
    double mBuildSeconds = 0;
};

}  // namespace qs::convert
