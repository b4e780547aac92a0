// Writes the OpenVDB-API test files of vdb_fixtures.h into a folder (for the CLI tests).
#include <cstdio>
#include <exception>

#include "vdb_fixtures.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: qs_make_vdb_testdata DIR\n");
        return 2;
    }
    try {
        qs::test::writeVdbFixtures(argv[1]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "qs_make_vdb_testdata: %s\n", e.what());
        return 1;
    }
    return 0;
}
