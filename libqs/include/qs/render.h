// QuadStack — direct rendering: the image formation every ray caster computes, and the
// CPU reference ray caster that runs on the QuadStack's sections (paper §6.2, §7.1, §7.3).
//
// One definition, several implementations: this reference (libqs/src/render_quadstack.cpp),
// the baselines' ray casters (dense 3D DDA, octree, block444 in converters/baselines/), the
// Embree B-rep baseline (converters/render/embree.cpp) and the OpenGL 4.5 compute shader
// (renderer/) all produce the image defined below, so images can be compared pixel for
// pixel. The shared per-ray arithmetic is in qs/detail/render_kernel.h.
//
// ## Image formation
//
// Frame. The volume occupies [0, w] × [0, h] × [0, d] in voxel units (a voxel is a unit
// cube; real proportions, the georeference's spacing, enter only through the camera's
// scale below); voxel (i, j, k) is the cube [i, i+1] × [j, j+1] × [k, k+1] and z points up.
//
// Camera. A pinhole at Camera::eye looking at Camera::target with up vector Camera::up
// and vertical field of view fovY, all in *display space*: voxel coordinates times
// Camera::scale per axis (s = (1, 1, 1) by default, display space is then the voxel
// frame). A display space of real proportions and a vertical exaggeration is
// s = (dx, dy, E · dz) / dx for a spacing (dx, dy, dz). With f = normalize(target − eye),
// r = normalize(f × up), u = r × f (in display space, computed in double), the
// voxel-space frame is eye' = eye / s, f' = f / s, r' = r / s, u' = u / s (per axis, in
// double, then rounded to float; dividing by 1 changes nothing, so s = (1, 1, 1) is
// the unscaled camera bit for bit). With tanY = tan(fovY / 2), tanX = tanY · width /
// height, pixel (px, py) (py = 0 is the top row) casts the ray through its centre:
//     sx = ((px + 0.5) · (2 / width) − 1) · tanX,  sy = (1 − (py + 0.5) · (2 / height)) · tanY
//     dir = normalize(f' + sx · r' + sy · u')
// in 32-bit float in this order: the display-space ray mapped to voxel space (the map is
// linear) and normalised there. An orthographic camera (Camera::orthoHeight = H > 0, the
// view's height in display units) has tanY = H / 2 instead, and every pixel casts a ray
// along the view direction from its point on the plane through the eye:
//     origin = eye' + sx · r' + sy · u',  dir = normalize(f')
// (the same float order). A direction component whose magnitude is below 1e-12 is
// replaced by ±1e-12 (its sign; + for zero), so 1 / dir is finite. The ray parameter t
// is the Euclidean distance from the ray's origin (the eye; for an orthographic camera
// its point on the eye's plane) in voxel units, whatever the scale: depth,
// path lengths and so the opacity per voxel of path length are voxel-space quantities
// (a scale changes where rays go, not what a run of voxels absorbs).
//
// Plane crossings. The ray meets the plane {axis = k} (k an integer) at
//     t = (float(k) − eye[axis]) · (1 / dir[axis])            (float32, never incremental)
// Every segment boundary of every implementation is such a crossing (or 0 at the eye),
// computed with this one formula, so all of them agree bit for bit on where the ray enters
// and leaves every voxel, node, block and heightfield run.
//
// Clip box. A box of voxels [x0, x1) × [y0, y1) × [z0, z1) (RenderSettings::clip, default
// the whole volume). The ray is considered for t in [tIn, tOut): tIn = max(0, entry
// crossings of the box's planes), tOut = min(exit crossings). Outside it nothing is seen.
//
// Pieces and runs. The ray is inside voxel (i, j, k) for t in
// [max(entry crossings of its three slabs), min(exit crossings)] ∩ [tIn, tOut]; only pieces
// of positive length count (a ray through an edge or a corner spends no length in the
// voxels it only touches). Consecutive pieces of the same attribute value whose ends
// coincide form a *run* (t0, t1) of one value: runs are what is integrated, so a run
// evaluated in one step (a heightfield interval, an octree node) and the same run
// walked voxel by voxel give the same numbers.
//
// Transfer function. Per attribute value an RGB colour (0..1, used as given: no colour
// space conversion), an opacity per voxel of path length in [0, 1] and a visible flag
// (TransferFunction). A value is *shown* when it is visible and its opacity is > 0. Its
// optical density is k = −log2(1 − opacity) (k = 1e30 for opacity 1): a run of length L
// lets 2^(−k·L) = (1 − opacity)^L of the light through.
//
// Composite mode (front-to-back emission–absorption, exact for piecewise-constant
// values). State: colour C = 0 (premultiplied RGB), optical depth τ = 0 (transmittance
// T = 2^(−τ)). For each run of a shown value, in increasing t, with τ' = τ + k·(t1 − t0):
//     if τ' > 8 (T would drop below 1/256): C += 2^(−τ) · rgb, T = 0, the ray stops
//                                            (early termination: the run is opaque)
//     else:                                  C += (2^(−τ) − 2^(−τ')) · rgb, τ = τ'
// which is C += T · α · rgb with α = 1 − (1 − opacity)^L. Depth = t0 of the first run of a
// shown value. Because τ + k·(t1 − t0) grows with t1, a walker that sees a run piece by
// piece may stop as soon as it exceeds 8 on the part seen so far: the result is the same.
//
// Surface mode. The first piece (positive length) of a shown value is the hit; depth = its
// t0 (the distance at which the ray enters that voxel). Its normal is the entering face's:
// the axis whose slab entry crossing equals t0, tested in the order x, y, z (no axis when
// t0 is 0, the eye inside the voxel). Light model: a fixed directional light
// L = (0.36, 0.48, 0.80), two-sided Lambert with ambient, shade = 0.25 + 0.75 · |L[axis]|
// (x faces 0.52, y faces 0.61, z faces 0.85; 1 without an axis); colour = shade · rgb,
// opaque. No lighting in composite mode.
//
// Output. Premultiplied RGBA over the background (straight RGBA `bg`): with the ray's
// final C and T (surface: C = shade · rgb and T = 0 on a hit, C = 0 and T = 1 on a miss),
//     rgba = (C + T · bg.a · bg.rgb, (1 − T) + T · bg.a),
// and depth = the hit / first-run distance, +infinity where the ray shows nothing.
//
// ## The QuadStack traversal (render_quadstack.cpp; what the GLSL port implements)
//
// Data read: the tree, gstack table, heightfield directory and payloads (through
// heightfieldSample, the block codec's O(1) random access; on the CPU the renderer's
// decoded raw16 copies where it holds them), the MIPS section, and a table
// of TfTexel {r, g, b, k} per palette index (detail/render_kernel.h). Per ray: a path
// `lv[0..k]` of at most 34 levels (rectangle, node, one counter) and, inside a column
// walk, a stack of at most 34 frames; two 8-entry caches of heightfield results. No
// recursion, no allocation.
//
// Regions are the rectangles of the implicit quadtree (layout.h's split rule): levels
// 0..D of the path are real nodes, deeper levels are virtual subdivisions of the leaf
// lv[D] by the same rule. Heightfield domains are lv[record.depth].rect.
//
// 0. Entry column: the column the ray enters at tIn is walked exactly first (3), over
//    [tIn, its exit). A ray that meets a shown voxel at once (a solid side or bottom)
//    is then done without any region analysis. t = that column's exit.
// 1. R = lv[k].rect; tExit = min(R's x and y exit crossings, tOut). Analyse R over
//    (t, tExit) (below).
// 2. EMPTY: skip R. COVERED(a), composite mode only: one run [t, tExit] of value a.
//    REFINE: if R is at most 16 × 16, walk R's columns (3) from the level that decides
//    R (walkLevel, when one does) or else from the first non-exact level; when R is a
//    real node with children, each column is walked with its own path of real nodes
//    down to its leaf (below 16 × 16 the analyses of further descents cost more than
//    they skip). Otherwise descend: k + 1 = the child of R that holds the ray just after
//    t (a real node when lv[k] is a real node with children), and go to 1.
// 3. Column walk: a 2D DDA over the region's columns; in each column the path's gstacks
//    are walked from level j0 down like the column query (query.cpp), intervals in ray
//    order (bottom-up when dir.z > 0, else top-down). The interval holding the ray just
//    after the range start is found by binary search over the tops (restricted to the
//    deciding level's touched intervals when there is one); each interval's piece is
//    [max(a, its entry plane's crossing), min(b, its exit plane's crossing)]; a wildcard
//    piece is walked in the next level's gstack (a frame per level). Heights the search
//    sampled are reused for the piece ends; a per-column cache keeps the last samples of
//    8 heightfield records (wildcards of consecutive levels share tops).
// 4. Advance: t = tExit; stop at tOut or when the sink is finished; go up while lv[k]
//    does not hold the ray just after t, descend into the child of lv[k] that does
//    (without analysing lv[k] again), go to 1.
// Every step descends (at most 33 in a row) or moves t to a strictly larger crossing:
// no iteration cap is needed.
//
// The CPU caster adds one test that the GLSL port does not have (QuadStackRenderer's shown
// extent): until the sink has met a shown piece, a region in 1 whose z range over
// (t, tExit), widened as the analysis's window, misses the extent of the shown values over
// R's columns (the pyramid level whose texels are at least R's size) is EMPTY without an
// analysis, and a column in 0 or 3 whose range misses its own extent is not walked. What
// it skips holds no shown voxel, so the sink gets the same shown pieces and the image is
// the same.
//
// Two more CPU steps that the GLSL port does not take, each giving the pieces step 3
// gives (a run split where the dense DDA's is not merges again in the sink: same key,
// contiguous t; every split is at a plane crossing):
// - In 2, a region whose ray part lies inside one brick interval in every column (the
//   levels above exact) is a voxel DDA over the region's box in that brick (BRICK).
// - In 2, a REFINE region of at most 16 × 16 is walked level by level from its first
//   non-exact level j: over the window's intervals of level j, in ray order, the part of
//   (t, tExit) where the ray's z lies at or above the interval's bottom's maximum and
//   below its top's minimum over R (the mipmaps' bounds) is one run (a terminal), a voxel
//   DDA (a brick), or the same walk at level j + 1 (a wildcard); only the parts between
//   are walked column by column (3) from level j.
//
// Analysis of R over (a, b). The window [wLo, wHi] is the range of z slabs the ray can be
// in: floor of z at a and b, widened by 1/64 voxel (a superset only makes verdicts more
// cautious). Level j runs from the parent's exact count to min(k, D), over node n_j's
// gstack; the bounds of interval tops over R come from the MIPS section (the level whose
// texels are at least R's size: R overlaps at most 2 × 2 texels; inline and constant
// tops exactly; an 8-entry cache per analysis). Interval i (bottom = top of i − 1, or 0
// for the first) can hold a window slab iff Tmax_i > wLo and Bmin_i ≤ wHi — the touched
// intervals are contiguous, the first found by binary search on Tmax — and holds all of
// them in every column iff Bmax_i ≤ wLo and Tmin_i > wHi (covers).
//   - A touched shown terminal: COVERED if it is the only one touched, covers and every
//     level above was exact (one covering wildcard); else REFINE. When the levels above
//     are exact and only terminals are touched at level j, R is decided by level j alone
//     (walkLevel = j with the touched range), which a small region walks directly.
//   - Only hidden terminals touched: EMPTY. Wildcards: the next level's window is the
//     hull of [max(wLo, Bmin), min(wHi, Tmax − 1)] over them; one covering wildcard (and
//     nothing else) makes level j exact. At j = k with real children: REFINE. A node
//     without gstack passes the window on unchanged.
// The number of leading exact levels is stored with R and is its children's start (their
// rays are sub-ranges of R's).
//
// Surface hits are always found by column walks: the entering face needs the voxel,
// whose z slab is slab-after(t0) (the DDA's voxel), so the normal is the DDA's.
//
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "qs/attributes.h"
#include "qs/quadstack.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs {

enum class RenderMode : uint8_t {
    kSurface = 0,    // first shown voxel, shaded with its entering face's normal
    kComposite = 1,  // front-to-back emission–absorption with early termination
};

// "surface" / "composite".
const char* renderModeName(RenderMode mode);
// Parses "surface" or "composite"; kInvalidArgument otherwise.
Expected<RenderMode> parseRenderMode(const std::string& name);

// A pinhole camera in display space: voxel coordinates times `scale` per axis (with the
// default scale, the volume frame in voxel units).
struct Camera {
    std::array<double, 3> eye{0, 0, 0};     // position (display units)
    std::array<double, 3> target{0, 0, 0};  // point looked at (display units)
    std::array<double, 3> up{0, 0, 1};      // up vector (display space; not parallel to target − eye)
    double fovY = 40.0;                     // vertical field of view (degrees, in (0, 180))
    std::array<double, 3> scale{1, 1, 1};   // display units per voxel along x, y, z (finite, > 0)
    // 0: perspective (the pinhole above). > 0: orthographic, parallel rays along the view
    // direction; the view is orthoHeight display units high (fovY is then not used).
    double orthoHeight = 0;
    bool orthographic() const { return orthoHeight > 0; }
};

inline constexpr double kDefaultFovY = 40.0;  // degrees

// A camera on a sphere around the centre of the volume's bounding box, looking at it:
// `azimuth` (degrees) is measured in the xy plane from +x towards +y, `elevation`
// (degrees, −90..90, exclusive) above the xy plane, `distance` in multiples of the
// distance at which the bounding sphere of [0, w] × [0, h] × [0, d] just fits the
// vertical field of view (radius / sin(fovY / 2)); up is +z.
Camera orbitCamera(const Dims& dims, double azimuth, double elevation, double distance,
                   double fovY = kDefaultFovY);
// The same around the display-space box [0, w · scale[0]] × [0, h · scale[1]] ×
// [0, d · scale[2]]; the camera carries `scale`. With scale (1, 1, 1) it is the camera
// above, bit for bit.
Camera orbitCamera(const Dims& dims, const std::array<double, 3>& scale, double azimuth, double elevation,
                   double distance, double fovY = kDefaultFovY);
// Real proportions: display units per voxel (1, dy / dx, E · dz / dx) for a voxel spacing
// (dx, dy, dz) (a georeference's: qs/georef.h voxelSpacing) and a vertical exaggeration E,
// the Camera::scale of a model shown as it is in the world, E times taller.
std::array<double, 3> proportionalScale(const std::array<double, 3>& spacing, double exaggeration);
// The vertical exaggeration that shows a model neither flat nor needle-thin: the largest
// E = 1, 2 or 5 × 10^k whose displayed height E · d · dz is at most half the larger
// horizontal extent max(w · dx, h · dy), so the height shown is 1/5 .. 1/2 of it.
double autoExaggeration(const Dims& dims, const std::array<double, 3>& spacing);
// The largest 1, 2 or 5 × 10^k that is not above x (x > 0; a relative 1e-9 absorbs the
// rounding of x and of log10): scale bars, exaggerations.
double niceBelow(double x);

// How a model is shown with its real proportions (qs render, qs view, Python render()):
// the voxel spacing (CRS units per voxel; 1 without a georeference), the CRS's linear unit
// ("" without one) and the vertical exaggeration. Display space is voxel space times scale().
struct Proportions {
    std::array<double, 3> spacing{1, 1, 1};
    std::string unit;
    double exaggeration = 1;
    bool automatic = false;  // the exaggeration was chosen ("auto")
    std::array<double, 3> scale() const { return proportionalScale(spacing, exaggeration); }
};
// The proportions of a model with georeference g (none: voxel proportions). exaggeration
// none is "auto": autoExaggeration with a georeference, 1 without one (the true proportions
// are unknown). kInvalidArgument when the georeference's spacing or the exaggeration is not
// finite and positive.
Expected<Proportions> proportionsOf(const std::optional<Georeference>& g, const Dims& dims,
                                    std::optional<double> exaggeration);

// The orthographic camera that shows the plane through c.target, perpendicular to the view,
// as the perspective camera c does: orthoHeight = 2 · |target − eye| · tan(fovY / 2) in
// display space; eye, target, up, fovY and scale are kept. A camera that is orthographic
// already is returned as it is.
Camera orthographicCamera(const Camera& c);

// The five standard views used by the benchmarks, defined from the bounding box so that
// they fit any dataset (orbitCamera parameters azimuth, elevation, distance):
//   0  ( 35°,  30°, 1.0)  oblique from above, the whole volume
//   1  (125°,  18°, 0.9)  low oblique from the other side
//   2  (215°,  55°, 0.6)  steep and close: only the centre, every ray hits
//   3  (300°,   8°, 1.0)  grazing, along the layers
//   4  ( 60°, −35°, 1.0)  from below (the paper's Terrain 1 outlier: no empty space to skip)
inline constexpr uint32_t kStandardViewCount = 5;
struct OrbitParams {
    double azimuth = 0, elevation = 0, distance = 1;
};
// kOutOfRange for view >= kStandardViewCount.
Expected<OrbitParams> standardViewParams(uint32_t view);
Expected<Camera> standardView(const Dims& dims, uint32_t view);

// --- Transfer function ---------------------------------------------------------------

inline constexpr float kDefaultOpacity = 0.05f;  // per voxel of path length, for colour alpha 255

struct TfEntry {
    std::array<float, 3> rgb{1, 1, 1};  // colour, 0..1 (used as given)
    float opacity = kDefaultOpacity;    // opacity per voxel of path length, 0..1
    bool visible = true;
    bool operator==(const TfEntry&) const = default;
    // Shown: visible with opacity > 0 (hit in surface mode, integrated in composite).
    bool shown() const { return visible && opacity > 0.0f; }
};

// Value → TfEntry. Values without an explicit entry get the default rule: colour
// defaultAttributeColour(value), opacity kDefaultOpacity, visible — except the nodata
// value, which is hidden unless it has an entry.
class TransferFunction {
public:
    TransferFunction() = default;

    // The default transfer function of a volume: an entry per attribute-table entry with
    // rgb = colour / 255, opacity = kDefaultOpacity · alpha / 255 and visible = alpha > 0
    // (alpha 0 marks air, pores, voids); nodata hidden.
    static TransferFunction fromAttributes(const AttributeTable& table, std::optional<uint32_t> nodata);

    // The entry of a value (explicit or by the default rule).
    TfEntry lookup(uint32_t value) const;
    // Explicit entries, sorted by value.
    const std::vector<std::pair<uint32_t, TfEntry>>& entries() const { return mEntries; }
    std::optional<uint32_t> nodata() const { return mNodata; }

    // Sets the entry of `value` (replacing any).
    void set(uint32_t value, const TfEntry& entry);
    // Hides `value` (its other fields as lookup() gave them).
    void hide(uint32_t value);
    // Sets the opacity of `value`; kInvalidArgument unless 0 <= opacity <= 1.
    Status setOpacity(uint32_t value, float opacity);

    bool operator==(const TransferFunction&) const = default;

private:
    std::vector<std::pair<uint32_t, TfEntry>> mEntries;
    std::optional<uint32_t> mNodata;
};

// --- Settings and image --------------------------------------------------------------

struct RenderSettings {
    uint32_t width = 1280, height = 720;  // pixels
    Camera camera;
    RenderMode mode = RenderMode::kSurface;
    TransferFunction tf;
    std::optional<Box> clip;                    // voxel box [x0, x1) × ...; default the volume
    std::array<float, 4> background{0, 0, 0, 0};  // straight RGBA, 0..1
    unsigned threads = 0;                       // 0: all cores (work is split in 16 × 16 tiles)
};

inline constexpr uint32_t kMaxImageSide = 16384;

// Checks the settings against a volume's dims: size 1..kMaxImageSide, a finite camera
// whose eye differs from its target and whose up is not parallel to the view direction,
// a finite positive scale,
// fovY in (0, 180), a non-empty clip box inside the volume, background in [0, 1], and
// opacities in [0, 1]. kInvalidArgument naming the field.
Status checkRenderSettings(const RenderSettings& settings, const Dims& dims);

// A rendered frame. Row 0 is the top row.
struct Image {
    uint32_t width = 0, height = 0;
    std::vector<float> rgba;   // 4 floats per pixel: premultiplied RGBA
    std::vector<float> depth;  // per pixel: distance from the eye (voxel units), +inf: nothing
    const float* pixel(uint32_t x, uint32_t y) const { return rgba.data() + 4 * (size_t(y) * width + x); }
    float depthAt(uint32_t x, uint32_t y) const { return depth[size_t(y) * width + x]; }
};

// --- The QuadStack ray caster ----------------------------------------------------------

// Renders a QuadStack directly from its sections (tree, gstack table, heightfield
// directory and data, palette) and its MIPS section; it never decodes a volume (it may
// keep decoded copies of heightfields and bricks and the shown extent: below). Holds a
// view of the QuadStack, which must outlive it. Thread safety: render() may be called
// from several threads at once.
//
// Decoded copies (RendererOptions::decodedBytes): a block- or Rice-coded heightfield costs
// several dependent reads and bit extractions per sample and a brick voxel a payload
// decode, on every step of every ray. Within the budget, create() decodes them once into
// copies the traversal reads with one load each — every block- or Rice-coded heightfield
// as a raw16 (or raw32) field, every brick as its palette indices, column by column (z
// fastest: a column walk reads consecutive bytes) — and the image is the same bit for bit
// (the heights and the voxels are). Heightfields are decoded first (2 bytes a sample,
// with the heightfield data section copied beside them), then bricks (1, 2 or 4 bytes a
// voxel), each all or nothing; what does not fit is rendered from the payloads as stored.
struct RendererOptions {
    unsigned threads = 0;                      // for the mipmaps and the decoding; 0: all cores
    uint64_t decodedBytes = uint64_t(1) << 30;  // budget of the decoded copies; 0: none
    // Budget of the shown extent (below; 4 bytes a column, 8 from a depth of 2^16, and a
    // third more for its pyramid); none where it would need more, or with 0.
    uint64_t shownExtentBytes = uint64_t(1) << 30;
};

class QuadStackRenderer {
public:
    // Opens the QuadStack's MIPS section (validated layout); when it has none, builds
    // one that the renderer owns (buildMipmaps with its default first level). Fails on a
    // MIPS section that does not validate. Precondition: q passed validateStructure (a
    // file read by readFile did).
    static Expected<QuadStackRenderer> create(const QuadStack& q, unsigned threads = 0);
    static Expected<QuadStackRenderer> create(const QuadStack& q, const RendererOptions& options);

    // Renders one frame (checkRenderSettings first).
    Expected<Image> render(const RenderSettings& settings) const;
    // The same into `out` (resized); reuses its storage.
    Status renderInto(const RenderSettings& settings, Image& out) const;

    // Bytes of the mipmaps this renderer built itself (0 when it uses the file's).
    uint64_t ownedMipmapBytes() const;
    // The MIPS section in use (the file's or the renderer's).
    std::span<const uint8_t> mipmaps() const;
    // Bytes of the decoded copies (heightfields: directory and data; bricks: indices and
    // their table); 0 when it renders from the payloads as stored.
    uint64_t decodedHeightfieldBytes() const;
    uint64_t decodedBrickBytes() const;
    // Bytes of the shown-extent pyramid of the last transfer function rendered (below).
    uint64_t envelopeBytes() const;
    // Everything the renderer holds beside the QuadStack: owned mipmaps, decoded copies and
    // the shown-extent pyramid.
    uint64_t ownedBytes() const {
        return ownedMipmapBytes() + decodedHeightfieldBytes() + decodedBrickBytes() + envelopeBytes();
    }

    // The shown extent: for the shown values of a transfer function, per column the lowest
    // and the highest voxel z that a shown value (or a brick interval) occupies, and a
    // pyramid of their minimum and maximum over 2^k × 2^k columns. A ray whose z range over
    // a region or a column misses that extent meets nothing shown there, so the traversal
    // skips it without analysing its gstacks (qs/render.h, "The QuadStack traversal": a
    // region or column proved empty). Built at the first render with a set of shown values
    // (one pass over every column), kept for the next renders with the same set.
    struct Decoded;       // the decoded copies (render_quadstack.cpp)
    struct Envelope;      // the shown extent (render_quadstack.cpp)
    struct EnvelopeCache;

private:
    QuadStackRenderer() = default;
    const QuadStack* mQs = nullptr;
    std::shared_ptr<const std::vector<uint8_t>> mOwnedMips;
    std::span<const uint8_t> mMips;
    std::shared_ptr<const Decoded> mDecoded;
    std::shared_ptr<EnvelopeCache> mEnvelopes;
    std::shared_ptr<const Envelope> envelopeFor(const RenderSettings& s) const;
};

// One-shot convenience: QuadStackRenderer::create(q) then render(settings).
Expected<Image> renderQuadStack(const QuadStack& q, const RenderSettings& settings);

}  // namespace qs
