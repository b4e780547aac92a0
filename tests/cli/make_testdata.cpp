// Writes a small seeded layered volume as raw + sidecar for the CLI tests.
#include <cstdio>
#include <string>

#include "qs/convert/raw.h"
#include "test_support.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_testdata OUT.raw\n");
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
