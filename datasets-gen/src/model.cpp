#include "model.h"

#include <algorithm>

namespace qs::gen::detail {

namespace {

using Segment = Profile::Segment;

void emitTo(std::vector<Segment>& out, double top, uint16_t value) {
    if (!out.empty()) {
        if (top <= out.back().top) return;  // empty piece
        if (out.back().value == value) {
            out.back().top = top;
            return;
        }
    }
    out.push_back({top, value});
}

// src's segments shifted down by `shift`, restricted to [lo, hi), appended to out
// (which must end at lo, or be empty when lo is -kTop).
void appendTo(std::vector<Segment>& out, const std::vector<Segment>& src, double lo, double hi, double shift) {
    double bottom = -Profile::kTop;
    for (const Segment& s : src) {
        const double top = s.top >= Profile::kTop ? Profile::kTop : s.top - shift;
        const double b = bottom;
        bottom = top;
        if (top <= lo) continue;
        if (b >= hi) break;
        emitTo(out, std::min(top, hi), s.value);
    }
}

}  // namespace

AttributeInfo attr(uint32_t value, const char* name, uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
    AttributeInfo info;
    info.value = value;
    info.name = name;
    info.rgba = {r, g, b, a};
    return info;
}

FamilyInfo makeInfo(const char* name, const char* description, Dims dims, uint32_t valueCount,
                    std::vector<AttributeInfo> attributes, double minZScale, double previewZ) {
    FamilyInfo i;
    i.name = name;
    i.description = description;
    i.dims = dims;
    i.valueCount = valueCount;
    i.attributes = AttributeTable(std::move(attributes));
    i.minZScale = minZScale;
    i.previewZ = previewZ;
    return i;
}

uint16_t Profile::at(double z) const {
    for (const Segment& s : mSeg)
        if (z < s.top) return s.value;
    return mSeg.back().value;
}

void Profile::emit(double top, uint16_t value) { emitTo(mSeg, top, value); }

void Profile::appendRange(const Profile& src, double lo, double hi, double shift) {
    appendTo(mSeg, src.mSeg, lo, hi, shift);
}

void Profile::paint(double lo, double hi, uint16_t value) {
    if (!(hi > lo)) return;
    mTmp.clear();
    appendTo(mTmp, mSeg, -kTop, lo, 0);
    emitTo(mTmp, hi, value);
    appendTo(mTmp, mSeg, hi, kTop, 0);
    mSeg.swap(mTmp);
}

void Profile::spliceAbove(double z, const Profile& above) {
    mTmp.clear();
    appendTo(mTmp, mSeg, -kTop, z, 0);
    appendTo(mTmp, above.mSeg, z, kTop, 0);
    mSeg.swap(mTmp);
}

void Profile::fault(double zf, double throwDown) {
    mTmp.clear();
    appendTo(mTmp, mSeg, -kTop, zf, 0);
    appendTo(mTmp, mSeg, zf, kTop, throwDown);
    mSeg.swap(mTmp);
}

void RunRow::fill(uint32_t z0, uint32_t nz, uint16_t* out) const {
    const uint32_t w = start.empty() ? 0 : uint32_t(start.size() - 1), z1 = z0 + nz;
    for (uint32_t x = 0; x < w; ++x) {
        uint32_t z = z0;
        for (uint32_t r = start[x]; r < start[x + 1] && z < z1; ++r) {
            const uint32_t top = std::min<uint32_t>(runs[r].top, z1);
            const uint16_t v = runs[r].value;
            for (; z < top; ++z) out[size_t(z - z0) * w + x] = v;
        }
    }
}

void ColumnRunModel::prepareRow(uint32_t y) {
    const uint32_t w = mFrame.dims.w;
    RunRow& row = mRows[y];
    row.reset(w);
    Profile prof, work;
    for (uint32_t x = 0; x < w; ++x) {
        row.startColumn(x);
        prof.reset(0);
        column(x, y, prof, work);
        uint32_t prev = 0;
        const size_t first = row.runs.size();
        for (const Profile::Segment& s : prof.segments()) {
            const uint32_t t = s.top >= Profile::kTop ? mFrame.dims.d : mFrame.voxelsBelow(s.top);
            if (t <= prev) continue;
            if (row.runs.size() > first && row.runs.back().value == s.value)
                row.runs.back().top = uint16_t(t);
            else
                row.runs.push_back({s.value, uint16_t(t)});
            prev = t;
        }
    }
    row.finish();
}

}  // namespace qs::gen::detail
