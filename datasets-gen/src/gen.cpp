// QuadStack datasets — family registry, dims, and the generating slab source.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "model.h"
#include "qs/detail/parallel.h"

namespace qs::gen {

namespace detail {

const std::vector<FamilyDef>& registry() {
    static const std::vector<FamilyDef> families = [] {
        std::vector<FamilyDef> v;
        addGeologyFamilies(v);
        addBatteryFamily(v);
        addWingFamily(v);
        addMagneticFamily(v);
        addEdgeFamilies(v);
        addPaperStatsFamilies(v);
        return v;
    }();
    return families;
}

}  // namespace detail

namespace {

using detail::FamilyDef;
using detail::Frame;
using detail::Model;

// Models store heights and values in 16 bits.
constexpr uint32_t kMaxDepth = 0xFFFF;

Expected<const FamilyDef*> findFamily(std::string_view name) {
    for (const FamilyDef& f : detail::registry())
        if (f.info.name == name) return &f;
    std::string known;
    for (const FamilyDef& f : detail::registry()) known += (known.empty() ? "" : ", ") + f.info.name;
    return Status(ErrorCode::kNotFound, "unknown family '" + std::string(name) + "' (known: " + known + ")");
}

Expected<uint32_t> scaledAxis(uint32_t n, double scale, const char* axis) {
    const double v = std::floor(double(n) * scale + 0.5);
    if (v > double(0xFFFFFFFFu))
        return Status(ErrorCode::kDimsOverflow, std::string("scaled ") + axis + " extent exceeds 2^32 - 1");
    return uint32_t(std::max(1.0, v));
}

// Fills out with box-shaped data: value of (x, y, z) at
// ((z - z0) * (y1 - y0) + (y - y0)) * (x1 - x0) + (x - x0), in the volume's type.
void fillBox(const Model& model, const VolumeDesc& desc, const Box& box, void* out, unsigned threads) {
    const uint32_t w = desc.dims.w, nz = box.z1 - box.z0;
    const size_t bw = box.x1 - box.x0, bh = box.y1 - box.y0, bytes = attrBytes(desc.type);
    auto* dst = static_cast<uint8_t*>(out);
    qs::detail::parallelFor(bh, threads, [&](uint64_t i) {
        const uint32_t y = box.y0 + uint32_t(i);
        std::vector<uint16_t> row(size_t(nz) * w);
        model.fillRow(y, box.z0, nz, row.data());
        for (uint32_t k = 0; k < nz; ++k) {
            const uint16_t* src = row.data() + size_t(k) * w + box.x0;
            uint8_t* d = dst + ((size_t(k) * bh + i) * bw) * bytes;
            switch (desc.type) {
                case AttrType::kU8:
                    for (size_t x = 0; x < bw; ++x) d[x] = uint8_t(src[x]);
                    break;
                case AttrType::kU16: std::memcpy(d, src, bw * 2); break;
                default:
                    for (size_t x = 0; x < bw; ++x) {
                        const uint32_t v = src[x];
                        std::memcpy(d + 4 * x, &v, 4);
                    }
                    break;
            }
        }
    });
}

// A model with its rows prepared on demand (once each).
class PreparedModel {
public:
    PreparedModel(std::unique_ptr<Model> model, uint32_t rows) : mModel(std::move(model)), mPrepared(rows, 0) {}
    const Model& model() const { return *mModel; }
    void prepare(uint32_t y0, uint32_t y1, unsigned threads) {
        if (!mModel->needsPrepare()) return;
        std::vector<uint32_t> todo;
        for (uint32_t y = y0; y < y1; ++y)
            if (!mPrepared[y]) todo.push_back(y);
        qs::detail::parallelFor(todo.size(), threads, [&](uint64_t i) { mModel->prepareRow(todo[i]); });
        for (uint32_t y : todo) mPrepared[y] = 1;
    }

private:
    std::unique_ptr<Model> mModel;
    std::vector<uint8_t> mPrepared;
};

class GenSource final : public SlabSource {
public:
    GenSource(VolumeDesc desc, std::unique_ptr<Model> model, unsigned threads)
        : mDesc(desc), mModel(std::move(model), desc.dims.h), mThreads(threads) {}
    const VolumeDesc& desc() const override { return mDesc; }
    Status read(uint32_t z0, uint32_t nz, void* out) override {
        const Dims& d = mDesc.dims;
        if (nz == 0 || uint64_t(z0) + nz > d.d)
            return {ErrorCode::kOutOfRange, "slab [" + std::to_string(z0) + ", " + std::to_string(uint64_t(z0) + nz) +
                                                ") is outside the volume's depth " + std::to_string(d.d)};
        mModel.prepare(0, d.h, mThreads);
        fillBox(mModel.model(), mDesc, Box{0, 0, z0, d.w, d.h, z0 + nz}, out, mThreads);
        return Status::ok();
    }

private:
    VolumeDesc mDesc;
    PreparedModel mModel;
    unsigned mThreads;
};

struct Resolved {
    const FamilyDef* family;
    VolumeDesc desc;
    Frame frame;
};

Expected<Resolved> resolve(const GenParams& p) {
    QS_ASSIGN_OR_RETURN(const FamilyDef* f, findFamily(p.family));
    QS_ASSIGN_OR_RETURN(Dims dims, resolveDims(p));
    Resolved r{f, {dims, p.type, f->info.nodata}, {}};
    if (r.desc.nodata && *r.desc.nodata > attrMaxValue(p.type)) r.desc.nodata.reset();
    const Dims& m = f->info.dims;
    r.frame.dims = dims;
    r.frame.sx = double(m.w) / double(dims.w);
    r.frame.sy = double(m.h) / double(dims.h);
    r.frame.sz = double(m.d) / double(dims.d);
    r.frame.seed = p.seed;
    return r;
}

}  // namespace

std::vector<std::string> familyNames() {
    std::vector<std::string> names;
    for (const FamilyDef& f : detail::registry()) names.push_back(f.info.name);
    return names;
}

Expected<FamilyInfo> familyInfo(std::string_view name) {
    QS_ASSIGN_OR_RETURN(const FamilyDef* f, findFamily(name));
    return f->info;
}

Expected<Dims> resolveDims(const GenParams& p) {
    QS_ASSIGN_OR_RETURN(const FamilyDef* f, findFamily(p.family));
    Dims dims;
    if (p.dims) {
        dims = *p.dims;
    } else {
        if (!(p.scale > 0) || !std::isfinite(p.scale)) {
            char got[32];
            std::snprintf(got, sizeof got, "%g", p.scale);
            return Status(ErrorCode::kInvalidArgument, std::string("scale must be a positive number (got ") + got + ")");
        }
        const Dims& m = f->info.dims;
        QS_ASSIGN_OR_RETURN(dims.w, scaledAxis(m.w, p.scale, "x"));
        QS_ASSIGN_OR_RETURN(dims.h, scaledAxis(m.h, p.scale, "y"));
        QS_ASSIGN_OR_RETURN(dims.d, scaledAxis(m.d, std::max(p.scale, f->info.minZScale), "z"));
    }
    QS_RETURN_IF_ERROR(checkDims(dims, p.type));
    if (dims.d > kMaxDepth)
        return Status(ErrorCode::kLimitExceeded, "depth " + std::to_string(dims.d) + " exceeds the generators' limit of " +
                                                     std::to_string(kMaxDepth) + " planes");
    return dims;
}

Expected<std::unique_ptr<SlabSource>> makeSource(const GenParams& params) {
    QS_ASSIGN_OR_RETURN(Resolved r, resolve(params));
    return std::unique_ptr<SlabSource>(new GenSource(r.desc, r.family->make(r.frame), params.threads));
}

Expected<Volume> generate(const GenParams& params) {
    QS_ASSIGN_OR_RETURN(std::unique_ptr<SlabSource> src, makeSource(params));
    return readAll(*src);
}

Expected<Volume> generateBox(const GenParams& params, const Box& box) {
    QS_ASSIGN_OR_RETURN(Resolved r, resolve(params));
    const Dims& d = r.desc.dims;
    if (box.x0 >= box.x1 || box.y0 >= box.y1 || box.z0 >= box.z1 || box.x1 > d.w || box.y1 > d.h || box.z1 > d.d)
        return Status(ErrorCode::kOutOfRange, "box is empty or outside the volume");
    QS_ASSIGN_OR_RETURN(Volume v, Volume::create({box.dims(), r.desc.type, r.desc.nodata}));
    PreparedModel model(r.family->make(r.frame), d.h);
    model.prepare(box.y0, box.y1, params.threads);
    fillBox(model.model(), r.desc, box, v.data(), params.threads);
    return v;
}

}  // namespace qs::gen
