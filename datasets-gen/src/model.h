// QuadStack datasets — the generator models behind every family.
//
// A Model computes the values of one row y (all x) for a range of planes; the slab
// source calls it for the rows of a slab in parallel. Models describe their geometry
// in "model units": voxels of the family's scale-1 grid (the paper's resolution), so a
// family looks the same at every scale and on any --dims; a Frame maps output voxel
// centres to model coordinates.
//
// Most families are layered: a column is a short list of runs that is cheap to store
// and costly to compute (noise, faults, erosion), so ColumnRunModel computes each
// column once into a per-row cache of (value, top) pairs and fills slabs from it. The
// cache is a few bytes per run: memory grows with w · h · runs, never with the volume.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "qs/gen/generate.h"

namespace qs::gen::detail {

// Output grid and model coordinates (model units per voxel on each axis).
struct Frame {
    Dims dims;
    double sx = 1, sy = 1, sz = 1;
    uint64_t seed = 1;

    double mx(uint32_t x) const { return (double(x) + 0.5) * sx; }  // model x of voxel centre
    double my(uint32_t y) const { return (double(y) + 0.5) * sy; }
    double mz(uint32_t z) const { return (double(z) + 0.5) * sz; }
    // Number of voxels (from z = 0) whose centre lies below model height `zm`, in [0, d].
    uint32_t voxelsBelow(double zm) const {
        const double t = std::floor(zm / sz + 0.5);
        return t <= 0 ? 0 : t >= double(dims.d) ? dims.d : uint32_t(t);
    }
};

class Model {
public:
    virtual ~Model() = default;
    // Whether prepareRow must run (once per row, before fillRow on that row).
    virtual bool needsPrepare() const { return false; }
    // Computes the per-row cache of row y. Rows are independent; any thread, any order.
    virtual void prepareRow(uint32_t y) { (void)y; }
    // Writes the values of row y for planes [z0, z0 + nz): out[k * w + x] is voxel
    // (x, y, z0 + k). Thread-safe for distinct rows.
    virtual void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const = 0;
};

// One run of a cached column: voxels below `top` (down to the previous top) hold value.
struct PackedRun {
    uint16_t value;
    uint16_t top;
};

// One row of a model cached as runs, column by column: the runs of column x are
// runs[start[x]] .. runs[start[x + 1] - 1], bottom-up.
struct RunRow {
    std::vector<PackedRun> runs;
    std::vector<uint32_t> start;  // w + 1 offsets into runs

    // Starts a row of w columns; startColumn(x) before the runs of column x; finish() after
    // the last column.
    void reset(uint32_t w) {
        runs.clear();
        start.assign(size_t(w) + 1, 0);
    }
    void startColumn(uint32_t x) { start[x] = uint32_t(runs.size()); }
    void finish() {
        start.back() = uint32_t(runs.size());
        runs.shrink_to_fit();
    }
    // Writes the voxels z0 .. z0 + nz - 1 of every column x to out[(z - z0) * w + x].
    void fill(uint32_t z0, uint32_t nz, uint16_t* out) const;
};

// Piecewise-constant value along a column in continuous model heights: segments
// bottom-up, each holding `value` up to `top` (exclusive); the last top is kTop.
class Profile {
public:
    static constexpr double kTop = 1e30;
    struct Segment {
        double top;
        uint16_t value;
    };

    void reset(uint16_t value) {
        mSeg.clear();
        mSeg.push_back({kTop, value});
    }
    const std::vector<Segment>& segments() const { return mSeg; }
    uint16_t at(double z) const;

    // Sets the value on [lo, hi).
    void paint(double lo, double hi, uint16_t value);
    // Keeps this profile below z and takes `above` (unshifted) from z up.
    void spliceAbove(double z, const Profile& above);
    // A normal fault with vertical throw: above the fault plane at height zf the column
    // holds what was `throwDown` higher (the hanging wall moved down).
    void fault(double zf, double throwDown);

    // Appends src's segments shifted down by `shift`, restricted to [lo, hi).
    void appendRange(const Profile& src, double lo, double hi, double shift);
    void clear() { mSeg.clear(); }
    void emit(double top, uint16_t value);

private:
    std::vector<Segment> mSeg;
    std::vector<Segment> mTmp;
};

// A layered model whose columns are computed once and cached as runs.
class ColumnRunModel : public Model {
public:
    explicit ColumnRunModel(const Frame& frame) : mFrame(frame), mRows(frame.dims.h) {}
    bool needsPrepare() const override { return true; }
    void prepareRow(uint32_t y) override;
    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override { mRows[y].fill(z0, nz, out); }

protected:
    // Computes column (x, y) as a profile in model heights; `work` is scratch reused
    // between the columns of a row.
    virtual void column(uint32_t x, uint32_t y, Profile& out, Profile& work) const = 0;
    const Frame& frame() const { return mFrame; }

private:
    Frame mFrame;
    std::vector<RunRow> mRows;
};

// A model that keeps a few parameters per column (computed once, from the column's
// model coordinates) and evaluates voxels from them.
template <typename Params>
class ColumnParamModel : public Model {
public:
    explicit ColumnParamModel(const Frame& frame) : mFrame(frame), mRows(frame.dims.h) {}
    bool needsPrepare() const override { return true; }
    void prepareRow(uint32_t y) override {
        std::vector<Params>& row = mRows[y];
        row.resize(mFrame.dims.w);
        for (uint32_t x = 0; x < mFrame.dims.w; ++x) row[x] = params(mFrame.mx(x), mFrame.my(y));
    }

protected:
    // Parameters of the column at model coordinates (mx, my).
    virtual Params params(double mx, double my) const = 0;
    const Params& paramsAt(uint32_t x, uint32_t y) const { return mRows[y][x]; }
    const Frame& frame() const { return mFrame; }

private:
    Frame mFrame;
    std::vector<std::vector<Params>> mRows;
};

using ModelFactory = std::function<std::unique_ptr<Model>(const Frame&)>;
template <typename M>
ModelFactory factory() {
    return [](const Frame& f) -> std::unique_ptr<Model> { return std::make_unique<M>(f); };
}

// The registry: every family's description and model factory.
struct FamilyDef {
    FamilyInfo info;
    ModelFactory make;
};
const std::vector<FamilyDef>& registry();

// Family definitions, one function per source file.
void addGeologyFamilies(std::vector<FamilyDef>& out);  // strata, terrain1, terrain2
void addBatteryFamily(std::vector<FamilyDef>& out);
void addWingFamily(std::vector<FamilyDef>& out);
void addMagneticFamily(std::vector<FamilyDef>& out);
void addEdgeFamilies(std::vector<FamilyDef>& out);     // noise, checker, constant, ...
// terrain1-paper, ..., magnetic-paper: the five look-alikes with the paper's layer statistics.
void addPaperStatsFamilies(std::vector<FamilyDef>& out);

// Helpers for family descriptions and attribute tables.
AttributeInfo attr(uint32_t value, const char* name, uint8_t r, uint8_t g, uint8_t b, uint8_t a = 255);
FamilyInfo makeInfo(const char* name, const char* description, Dims dims, uint32_t valueCount,
                    std::vector<AttributeInfo> attributes = {}, double minZScale = 0, double previewZ = 0.5);

}  // namespace qs::gen::detail
