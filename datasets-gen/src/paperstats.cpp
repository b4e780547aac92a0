// QuadStack datasets — the "-paper" variants of the five look-alikes of the paper's Table 1:
// the same models with their columns simplified until their layer statistics match the
// paper's (maximum runs per column = the paper's "Max Layers"; mean runs per column as far
// as the paper's SBR size implies it). The families themselves stay as they are: the
// harder variants, with more runs per column than the paper's data.
//
// Simplification, per column, integers only (the wing is also drawn narrower along y, see
// its entry): the column's runs (value, length) bottom-up;
// while the column has more than Max_Runs runs or a run shorter than Min_Thickness voxels
// (model voxels, scaled to the output grid along z), the thinnest run (the lowest one among
// equals) takes the value of its thicker neighbour (the lower one among equals) and
// merges with it and with any other equal neighbour. The column keeps its length and
// its values; thin laminae disappear into the units around them, as in a coarser survey.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "model.h"

namespace qs::gen::detail {

namespace {

struct PaperStats {
    const char* base;
    uint32_t maxRuns;      // the paper's Max Layers (Table 1)
    double minThickness;   // model voxels
    double yScale;         // model y per output y, relative to the family's (> 1: the model
                           // occupies less of the box along y)
    const char* note;      // what it gives at scale 1 (documentation)
};

// Mean runs per column implied by the paper's SBR size (Table 1), assuming its SBR is laid
// out as ours (Sbr::compactBytes: a 4-byte column offset, a 1-byte value and a 2-byte top
// per run): runs per column = (bpv · d / 8 − 4) / 3. terrain1 (0.96 bpv, d 250): 8.7;
// terrain2 (0.48, 400): 6.7; battery (3.2, 210): 26.7; wing (0.54, 163): 2.3;
// magnetic (0.5, 512): 9.3.
constexpr PaperStats kPaper[] = {
    {"terrain1", 14, 6.0, 1.0, "max 14 and mean 9.1 runs per column at scale 1; the paper's SBR implies 8.7"},
    {"terrain2", 12, 22.0, 1.0,
     "max 11 and mean 8.9 runs per column at scale 1; the paper's SBR implies 6.7, which thinning reaches only "
     "with max 10 or fewer"},
    {"battery", 34, 2.0, 1.0, "max 34 and mean 28.1 runs per column at scale 1; the paper's SBR implies 26.7"},
    {"wing", 19, 1.0, 3.0,
     "the wing box drawn at a third of its chord, so that fewer columns cross it: max 13 and mean 2.2 runs per "
     "column at scale 1; the paper's SBR implies 2.3; its 19 layers are out of reach of a simplification of this "
     "model, whose columns cross at most 13 runs"},
    {"magnetic", 32, 1.0, 1.0,
     "max 32 and mean 21.9 runs per column at scale 1; the paper's SBR implies 9.3, which merging the one-voxel "
     "levels of the sheets undershoots (mean 6.4, max 25)"},
};

class PaperStatsModel final : public Model {
public:
    PaperStatsModel(const Frame& f, std::unique_ptr<Model> inner, uint32_t maxRuns, double minThickness)
        : mFrame(f), mInner(std::move(inner)), mMaxRuns(maxRuns), mRows(f.dims.h) {
        const double t = std::floor(minThickness / f.sz + 0.5);
        mMinLen = t < 1 ? 1 : uint32_t(t);
    }
    bool needsPrepare() const override { return true; }

    void prepareRow(uint32_t y) override {
        if (mInner->needsPrepare()) mInner->prepareRow(y);
        const uint32_t w = mFrame.dims.w, d = mFrame.dims.d;
        std::vector<uint16_t> buf(size_t(w) * d);
        mInner->fillRow(y, 0, d, buf.data());
        RunRow& row = mRows[y];
        row.reset(w);
        std::vector<uint16_t> value;
        std::vector<uint32_t> len;
        for (uint32_t x = 0; x < w; ++x) {
            value.clear(), len.clear();
            for (uint32_t z = 0; z < d; ++z) {
                const uint16_t v = buf[size_t(z) * w + x];
                if (!value.empty() && value.back() == v)
                    ++len.back();
                else
                    value.push_back(v), len.push_back(1);
            }
            simplify(value, len);
            row.startColumn(x);
            uint32_t top = 0;
            for (size_t i = 0; i < value.size(); ++i) {
                top += len[i];
                row.runs.push_back({value[i], uint16_t(top)});
            }
        }
        row.finish();
    }

    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override { mRows[y].fill(z0, nz, out); }

private:
    void simplify(std::vector<uint16_t>& value, std::vector<uint32_t>& len) const {
        while (value.size() > 1) {
            size_t t = 0;
            for (size_t i = 1; i < len.size(); ++i)
                if (len[i] < len[t]) t = i;
            if (len[t] >= mMinLen && value.size() <= mMaxRuns) return;
            // The thicker neighbour (the lower one among equals) absorbs run t.
            size_t n;
            if (t == 0)
                n = 1;
            else if (t + 1 == len.size())
                n = t - 1;
            else
                n = len[t + 1] > len[t - 1] ? t + 1 : t - 1;
            value[t] = value[n];
            // Merge run t with its equal neighbours.
            size_t lo = t, hi = t;
            while (lo > 0 && value[lo - 1] == value[t]) --lo;
            while (hi + 1 < value.size() && value[hi + 1] == value[t]) ++hi;
            uint32_t sum = 0;
            for (size_t i = lo; i <= hi; ++i) sum += len[i];
            len[lo] = sum;
            value.erase(value.begin() + lo + 1, value.begin() + hi + 1);
            len.erase(len.begin() + lo + 1, len.begin() + hi + 1);
        }
    }

    Frame mFrame;
    std::unique_ptr<Model> mInner;
    uint32_t mMaxRuns, mMinLen = 1;
    std::vector<RunRow> mRows;
};

std::string thickness(double t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", t);
    return buf;
}

}  // namespace

void addPaperStatsFamilies(std::vector<FamilyDef>& out) {
    std::vector<FamilyDef> added;
    for (const PaperStats& p : kPaper) {
        const auto base = std::find_if(out.begin(), out.end(), [&](const FamilyDef& f) { return f.info.name == p.base; });
        if (base == out.end()) continue;
        FamilyDef f = *base;
        f.info.name = std::string(p.base) + "-paper";
        f.info.description = f.info.description + "; with the paper's layer statistics: at most " +
                             std::to_string(p.maxRuns) + " runs per column" +
                             (p.minThickness > 1 ? ", runs thinner than " + thickness(p.minThickness) + " voxels merged" : "") +
                             (p.yScale != 1 ? ", drawn at 1/" + thickness(p.yScale) + " of its extent along y" : "");
        const ModelFactory inner = base->make;
        const uint32_t maxRuns = p.maxRuns;
        const double minThickness = p.minThickness, yScale = p.yScale;
        f.make = [inner, maxRuns, minThickness, yScale](const Frame& fr) -> std::unique_ptr<Model> {
            Frame scaled = fr;
            scaled.sy *= yScale;
            return std::make_unique<PaperStatsModel>(fr, inner(scaled), maxRuns, minThickness);
        };
        added.push_back(std::move(f));
    }
    for (FamilyDef& f : added) out.push_back(std::move(f));
}

}  // namespace qs::gen::detail
