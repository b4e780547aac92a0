#include "qs/source.h"

#include <algorithm>
#include <cstring>

namespace qs {

Status MemorySlabSource::read(uint32_t z0, uint32_t nz, void* out) {
    const Dims& d = mView.dims();
    if (uint64_t(z0) + nz > d.d) return {ErrorCode::kOutOfRange, "slab beyond the volume's depth"};
    const uint64_t plane = d.columns() * attrBytes(mView.type());
    std::memcpy(out, mView.data() + plane * z0, size_t(plane * nz));
    return Status::ok();
}

uint32_t slabPlanesFor(const VolumeDesc& desc, uint64_t targetBytes) {
    const uint64_t plane = std::max<uint64_t>(1, desc.dims.columns() * attrBytes(desc.type));
    return uint32_t(std::clamp<uint64_t>(targetBytes / plane, 1, std::max<uint32_t>(1, desc.dims.d)));
}

Expected<Sbr> buildSbr(SlabSource& source, const SbrOptions& options, uint64_t slabBytes) {
    const VolumeDesc desc = source.desc();
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    const uint32_t planes = slabPlanesFor(desc, slabBytes);
    std::vector<uint8_t> buf;
    try {
        buf.resize(size_t(desc.dims.columns() * attrBytes(desc.type) * planes));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "cannot allocate a slab buffer");
    }
    SbrBuilder builder(desc, options);
    for (uint32_t z = 0; z < desc.dims.d; z += planes) {
        const uint32_t nz = std::min(planes, desc.dims.d - z);
        QS_RETURN_IF_ERROR(source.read(z, nz, buf.data()));
        QS_RETURN_IF_ERROR(builder.addSlab(buf.data(), nz));
    }
    std::vector<uint8_t>().swap(buf);  // not held while the runs are gathered
    return builder.finish();
}

Expected<Volume> readAll(SlabSource& source) {
    QS_ASSIGN_OR_RETURN(Volume v, Volume::create(source.desc()));
    QS_RETURN_IF_ERROR(source.read(0, v.dims().d, v.data()));
    return v;
}

}  // namespace qs
