// The test vectors of format-spec/vectors as test parameters: the manifests parsed, the
// vectors' paths, file reading, the reader's options and the SHA-256 of a decoded volume.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "qs/io.h"
#include "sha256.h"

namespace qs::test {

inline const std::string kVectorDir = QS_VECTOR_DIR;  // set by tests/format/CMakeLists.txt

struct ValidVector {
    std::string file;
    uint32_t w = 0, h = 0, d = 0;
    std::string type;
    std::string sha256;
};

// A valid vector too large to decode whole: voxel values at given positions.
struct SampledVector {
    std::string file;
    uint32_t w = 0, h = 0, d = 0;
    std::string type;
    struct Sample {
        uint32_t x, y, z, value;
    };
    std::vector<Sample> samples;
};

// One variable of a vector of several (VARIABLES: `file index name type sha256`).
struct VariableVector {
    std::string file;
    uint32_t index = 0;
    std::string name, type, sha256;
};

struct InvalidVector {
    std::string file;
    int code = 0;
    std::string codeName;
};

inline std::vector<std::string> manifestLines(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] != '#') lines.push_back(line);
    return lines;
}

// The entries of a manifest, one per line: parse(line, entry) reads one from its line.
template <typename Entry, typename Parse>
std::vector<Entry> readManifest(const std::string& path, Parse&& parse) {
    std::vector<Entry> out;
    for (const std::string& line : manifestLines(path)) {
        std::istringstream s(line);
        Entry e;
        parse(s, e);
        out.push_back(std::move(e));
    }
    return out;
}

inline std::vector<ValidVector> validVectors() {
    return readManifest<ValidVector>(kVectorDir + "/MANIFEST", [](std::istream& s, ValidVector& v) {
        s >> v.file >> v.w >> v.h >> v.d >> v.type >> v.sha256;
    });
}

// SAMPLES: `file width height depth type x,y,z=value/x,y,z=value/... description`.
inline std::vector<SampledVector> sampledVectors() {
    return readManifest<SampledVector>(kVectorDir + "/SAMPLES", [](std::istream& s, SampledVector& v) {
        std::string samples;
        s >> v.file >> v.w >> v.h >> v.d >> v.type >> samples;
        std::istringstream ss(samples);
        for (std::string one; std::getline(ss, one, '/');) {
            SampledVector::Sample p{};
            if (std::sscanf(one.c_str(), "%u,%u,%u=%u", &p.x, &p.y, &p.z, &p.value) == 4) v.samples.push_back(p);
        }
    });
}

inline std::vector<VariableVector> variableVectors() {
    std::vector<VariableVector> out;
    for (const std::string& line : manifestLines(kVectorDir + "/VARIABLES")) {
        std::istringstream s(line);
        VariableVector v;
        s >> v.file >> v.index >> v.name >> v.type >> v.sha256;
        out.push_back(v);
    }
    return out;
}

inline std::vector<InvalidVector> invalidVectors() {
    return readManifest<InvalidVector>(kVectorDir + "/invalid/MANIFEST", [](std::istream& s, InvalidVector& v) {
        s >> v.file >> v.code >> v.codeName;
    });
}

// Where a vector's file is.
inline std::string pathOf(const ValidVector& v) { return kVectorDir + "/" + v.file; }
inline std::string pathOf(const SampledVector& v) { return kVectorDir + "/" + v.file; }
inline std::string pathOf(const InvalidVector& v) { return kVectorDir + "/invalid/" + v.file; }

// The reader's options of the vector tests: every check, full validation included.
inline ReadOptions fullValidation() {
    ReadOptions ro;
    ro.checkInvariant = true;
    return ro;
}

inline std::vector<uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

using vectors::sha256Hex;  // format-spec/tools/sha256.h

// Test parameters print as their file names (also in the names CTest gives the tests).
inline void PrintTo(const ValidVector& v, std::ostream* os) { *os << v.file; }
inline void PrintTo(const InvalidVector& v, std::ostream* os) { *os << v.file; }
inline void PrintTo(const SampledVector& v, std::ostream* os) { *os << v.file; }
inline void PrintTo(const VariableVector& v, std::ostream* os) { *os << v.file << ":" << v.name; }

// Test names from file names: "tiny_3x2x4_u8.qs" -> "tiny_3x2x4_u8".
inline std::string stem(const std::string& file) { return file.substr(0, file.rfind('.')); }

}  // namespace qs::test
