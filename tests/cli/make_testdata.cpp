// Writes the inputs of the CLI tests.
//   qs_make_testdata OUT.raw             a small seeded layered volume as raw + sidecar
//   qs_make_testdata --bomb OUT.qs       a valid file of a few hundred bytes declaring
//                                        2^18 x 2^18 x 2^26 voxels (one inline top)
//   qs_make_testdata --bomb-constant OUT.qs   the same with the top in a constant
//                                        (codec 1) heightfield record
#include <cstdio>
#include <string>

#include "qs/convert/raw.h"
#include "qs/io.h"
#include "test_support.h"

namespace {

// One root leaf with one interval over 2^36 columns: what a reader accepts within its
// default limits, and what full validation must not check column by column.
int writeBomb(const std::string& out, bool constantRecord) {
    const uint32_t d = 1u << 26;
    const qs::VolumeDesc desc{{1u << 18, 1u << 18, d}, qs::AttrType::kU8, std::nullopt};
    std::vector<qs::layout::HeightfieldRecord> hf;
    uint32_t top = qs::layout::kInlineTop | d;
    if (constantRecord) {
        hf.push_back({uint8_t(qs::layout::HfCodec::kConstant), 0, 0, 0, d, 0});
        top = 0;
    }
    hf.push_back({0, 0, 0, 0, 0, 0});  // sentinel
    qs::QuadStack q = qs::QuadStack::fromArrays(desc, {{0, 0}, {0, 1}}, {{0, top}}, std::move(hf), {}, {7});
    const qs::Status s = qs::writeFile(q, out);
    if (!s) std::fprintf(stderr, "make_testdata: %s\n", s.toString().c_str());
    return s ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::string(argv[1]) == "--bomb") return writeBomb(argv[2], false);
    if (argc == 3 && std::string(argv[1]) == "--bomb-constant") return writeBomb(argv[2], true);
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_testdata OUT.raw | --bomb OUT.qs | --bomb-constant OUT.qs\n");
        return 2;
    }
    qs::test::LayeredParams p;
    p.dims = {37, 29, 24};
    p.seed = 11;
    qs::Volume v = qs::test::makeLayered(p);
    const std::string out = argv[1];
    if (!qs::convert::writeRaw(out, v.view())) return 1;
    qs::convert::RawSidecar sc;
    sc.desc = v.desc();
    sc.attributes.set({1, "unit one", {200, 100, 50, 255}, {}});
    return qs::convert::writeSidecar(out + ".json", sc) ? 0 : 1;
}
