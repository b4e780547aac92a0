// QuadStack construction, step 5: the stored heightfields are encoded (codec.cpp) in
// parallel, each into its own buffer, then concatenated in first-reference order: the
// output does not depend on the thread count.
#include <algorithm>

#include "internal.h"
#include "qs/detail/parallel.h"

namespace qs::build_detail {

Status encodeHeightfields(const Sbr& sbr, const std::vector<StoredHf>& stored, const BuildOptions& options,
                          EncodedHeightfields& out, BuildStats& st) {
    const uint32_t d = sbr.dims().d;
    std::vector<layout::HeightfieldRecord>& records = out.records;
    records.resize(stored.size() + 1);
    std::vector<std::vector<uint8_t>> payloads(stored.size());
    std::vector<Status> errors(stored.size());
    detail::parallelFor(stored.size(), options.threads, [&](uint64_t i) {
        layout::HeightfieldRecord& r = records[i];
        const StoredHf& e = stored[i];
        if (!e.data && e.run == kNoRun) {
            r = {uint8_t(layout::HfCodec::kConstant), 0, 0, 0, d, 0};
            return;
        }
        thread_local std::vector<uint32_t> buffer;  // a leaf's tops, read from the SBR
        errors[i] = encodeHeightfield(e.samples(sbr, buffer), e.rect.w, e.rect.h, options.heightfields, r, payloads[i]);
        r.depth = uint8_t(e.depth);
        r.flags = 0;
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    std::vector<uint8_t>& data = out.data;
    uint64_t total = 0;
    for (const auto& p : payloads) total += p.size();
    data.reserve(total);
    const uint64_t rawBytesPerSample = d <= 0xFFFF ? 2 : 4;
    for (size_t i = 0; i < stored.size(); ++i) {
        records[i].offset = data.size();
        data.insert(data.end(), payloads[i].begin(), payloads[i].end());
        ++st.codecCount[codecSlot(records[i].codec)];
        if (records[i].codec == uint8_t(layout::HfCodec::kBlock)) ++st.blockSizeCount[records[i].param];
        if (stored[i].rect.w) {
            st.heightfieldSamples += stored[i].rect.area();
            st.rawHeightfieldBytes += stored[i].rect.area() * rawBytesPerSample;
        }
    }
    records.back() = {0, 0, 0, 0, 0, data.size()};
    return Status::ok();
}

}  // namespace qs::build_detail
