// QuadStack datasets — worst and edge cases: noise, checker, constant, single-layer,
// many-runs. They bound the method from both sides: a constant volume and a single
// heightfield are the best cases; white noise (every voxel its own run), a 3D
// checkerboard and columns of hundreds of thin laminae are the worst.
#include <array>

#include "model.h"
#include "noise.h"

namespace qs::gen::detail {

namespace {

// White noise over 256 values, per output voxel (no model scaling: noise at any size).
class NoiseModel final : public Model {
public:
    explicit NoiseModel(const Frame& f) : mFrame(f) {}
    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override {
        const uint64_t s = salt(mFrame.seed, 1);
        for (uint32_t k = 0; k < nz; ++k)
            for (uint32_t x = 0; x < mFrame.dims.w; ++x)
                out[size_t(k) * mFrame.dims.w + x] = uint16_t(hash3(s, x, y, z0 + k) >> 56);
    }

private:
    Frame mFrame;
};

// A 3D checkerboard of two values in cubes of 8 model voxels.
class CheckerModel final : public Model {
public:
    explicit CheckerModel(const Frame& f) : mFrame(f) {}
    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override {
        const Frame& f = mFrame;
        const int64_t cy = floorToInt(f.my(y) / 8);
        for (uint32_t k = 0; k < nz; ++k) {
            const int64_t cz = floorToInt(f.mz(z0 + k) / 8);
            for (uint32_t x = 0; x < f.dims.w; ++x)
                out[size_t(k) * f.dims.w + x] = uint16_t(1 + ((floorToInt(f.mx(x) / 8) + cy + cz) & 1));
        }
    }

private:
    Frame mFrame;
};

class ConstantModel final : public Model {
public:
    explicit ConstantModel(const Frame& f) : mFrame(f) {}
    void fillRow(uint32_t, uint32_t, uint32_t nz, uint16_t* out) const override {
        std::fill(out, out + size_t(nz) * mFrame.dims.w, uint16_t(1));
    }

private:
    Frame mFrame;
};

// One unit under a smooth surface, air above: a single heightfield.
class SingleLayerModel final : public ColumnRunModel {
public:
    explicit SingleLayerModel(const Frame& f) : ColumnRunModel(f) {}

protected:
    void column(uint32_t x, uint32_t y, Profile& p, Profile&) const override {
        const double mx = frame().mx(x), my = frame().my(y);
        const double surface = 64 + 22 * fbm2(salt(frame().seed, 1), mx, my, 120, 4);
        p.reset(0);
        p.paint(-Profile::kTop, surface, 1);
    }
};

// Thin laminae (varves) of 12 values, 2.5 to 6 model voxels thick, hundreds per column:
// the lamina at model height z in column (x, y) is the one at z' = a·z + b of a fixed
// sequence, where a and b vary smoothly with (x, y) (thickening and undulation).
// Per column: z' = a·z + b.
using LaminaMap = std::array<float, 2>;

class ManyRunsModel final : public ColumnParamModel<LaminaMap> {
public:
    explicit ManyRunsModel(const Frame& f) : ColumnParamModel(f) {
        const uint64_t s = salt(f.seed, 2);
        double top = -200;
        uint16_t prev = 0;
        for (uint64_t k = 0; top < 1600; ++k) {
            top += uniform(hash2(s, int64_t(k), 0), 2.5, 6.0);
            uint16_t v = uint16_t(1 + hash2(s, int64_t(k), 1) % 12);
            if (v == prev) v = uint16_t(1 + v % 12);
            mTops.push_back(top);
            mValues.push_back(v);
            prev = v;
        }
    }
    LaminaMap params(double mx, double my) const override {
        return {float(1 + 0.15 * fbm2(salt(frame().seed, 3), mx, my, 160, 3)),
                float(24 * fbm2(salt(frame().seed, 4), mx, my, 90, 4))};
    }
    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override {
        const Frame& f = frame();
        const uint32_t w = f.dims.w;
        for (uint32_t x = 0; x < w; ++x) {
            const double a = paramsAt(x, y)[0], b = paramsAt(x, y)[1];
            size_t k = size_t(std::upper_bound(mTops.begin(), mTops.end(), a * f.mz(z0) + b) - mTops.begin());
            for (uint32_t i = 0; i < nz; ++i) {
                const double zp = a * f.mz(z0 + i) + b;
                while (k + 1 < mTops.size() && mTops[k] <= zp) ++k;
                out[size_t(i) * w + x] = mValues[k];
            }
        }
    }

private:
    std::vector<double> mTops;
    std::vector<uint16_t> mValues;
};

}  // namespace

void addEdgeFamilies(std::vector<FamilyDef>& out) {
    out.push_back({makeInfo("noise", "worst case: white noise over 256 values, every voxel its own run",
                            {256, 256, 256}, 256),
                   factory<NoiseModel>()});
    out.push_back({makeInfo("checker", "worst case: 3D checkerboard of two values in 8-voxel cubes", {256, 256, 256},
                            2, {attr(1, "black", 30, 30, 30), attr(2, "white", 230, 230, 230)}),
                   factory<CheckerModel>()});
    out.push_back({makeInfo("constant", "best case: one value everywhere", {256, 256, 256}, 1,
                            {attr(1, "solid", 180, 160, 120)}),
                   factory<ConstantModel>()});
    FamilyInfo single = makeInfo("single-layer", "edge case: one unit below a smooth surface, air above (one heightfield)",
                                 {256, 256, 128}, 2, {attr(0, "air", 200, 225, 255, 0), attr(1, "ground", 170, 140, 90)},
                                 0.5);
    single.nodata = 0;
    out.push_back({std::move(single), factory<SingleLayerModel>()});
    out.push_back({makeInfo("many-runs", "worst case: undulating laminae of 12 values, hundreds of runs per column",
                            {256, 256, 1024}, 12, {}, 0.5),
                   factory<ManyRunsModel>()});
}

}  // namespace qs::gen::detail
