// The specification checked against the code: the annotated hex dump that closes
// format-spec/quadstack-format.md is the committed example file byte for byte, the
// error code table lists every qs::ErrorCode with its number and name, and the
// on-disk records have the sizes and offsets the field tables give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <regex>

#include "qs/qs.h"
#include "vectors.h"

namespace qs {
namespace {

std::string readText(const std::string& path) {
    const auto b = test::readBytes(path);
    return std::string(b.begin(), b.end());
}

const std::string kSpecPath = QS_SPEC_PATH;  // set by tests/format/CMakeLists.txt

// The bytes of the dump in the block that follows "<!-- hexdump: FILE -->": each line is
// an 8-digit hex offset, two spaces, then up to 16 bytes in a 48-character column.
std::vector<uint8_t> dumpBytes(const std::string& spec, const std::string& file, std::string& error) {
    const std::string marker = "<!-- hexdump: " + file + " -->";
    size_t pos = spec.find(marker);
    if (pos == std::string::npos) return error = "no marker " + marker, std::vector<uint8_t>{};
    pos = spec.find("```\n", pos);
    const size_t end = spec.find("```", pos + 4);
    std::istringstream block(spec.substr(pos + 4, end - pos - 4));
    std::vector<uint8_t> out;
    for (std::string line; std::getline(block, line);) {
        const bool dumpLine = line.size() >= 12 && std::all_of(line.begin(), line.begin() + 8, [](char c) {
            return std::isxdigit(uint8_t(c)) != 0;
        });
        if (!dumpLine) continue;  // the column headings
        const uint64_t offset = std::stoull(line.substr(0, 8), nullptr, 16);
        if (offset != out.size())
            return error = "line at offset " + line.substr(0, 8) + " after " + std::to_string(out.size()) + " bytes",
                   out;
        std::istringstream hex(line.substr(10, 48));
        for (std::string byte; hex >> byte;) out.push_back(uint8_t(std::stoul(byte, nullptr, 16)));
    }
    return out;
}

TEST(Spec, HexDumpIsTheExampleFile) {
    const std::string spec = readText(kSpecPath);
    ASSERT_FALSE(spec.empty()) << kSpecPath;
    std::string error;
    const auto dumped = dumpBytes(spec, "tiny_3x2x4_u8.qs", error);
    ASSERT_TRUE(error.empty()) << error;
    const auto file = test::readBytes(test::kVectorDir + "/tiny_3x2x4_u8.qs");
    ASSERT_EQ(dumped.size(), file.size());
    EXPECT_EQ(dumped, file);
}

TEST(Spec, ErrorCodeTableMatchesStatusH) {
    const std::string spec = readText(kSpecPath);
    for (int c = 0; c <= int(ErrorCode::kNotFound); ++c) {
        const std::string name(errorCodeName(ErrorCode(c)));
        const std::regex row("\\|\\s*" + std::to_string(c) + "\\s*\\|\\s*`" + name + "`\\s*\\|");
        EXPECT_TRUE(std::regex_search(spec, row)) << "no table row for code " << c << " `" << name << "`";
    }
}

// NanoVDB-style: the records of layout.h have the sizes and offsets of the spec's tables.
TEST(Spec, RecordLayouts) {
    EXPECT_EQ(sizeof(layout::Node), 8u);
    EXPECT_EQ(offsetof(layout::Node, firstChild), 0u);
    EXPECT_EQ(offsetof(layout::Node, firstInterval), 4u);
    EXPECT_EQ(sizeof(layout::Interval), 8u);
    EXPECT_EQ(offsetof(layout::Interval, attr), 0u);
    EXPECT_EQ(offsetof(layout::Interval, top), 4u);
    EXPECT_EQ(sizeof(layout::HeightfieldRecord), 16u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, codec), 0u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, depth), 1u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, param), 2u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, flags), 3u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, base), 4u);
    EXPECT_EQ(offsetof(layout::HeightfieldRecord, offset), 8u);
    EXPECT_EQ(kHeaderSize, 64u);
    EXPECT_EQ(kDirectoryEntrySize, 32u);
    EXPECT_EQ(kSectionAlignment, 64u);
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(kMagic), 8), std::string("\x89QSTK\r\n\x1a", 8));
    EXPECT_EQ(sectionName(kSectionTree), "TREE");
    EXPECT_EQ(kSectionTree, 0x45455254u);  // 'T' 'R' 'E' 'E' read as a little-endian u32
}

}  // namespace
}  // namespace qs
