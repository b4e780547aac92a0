// Annotated hex dump of a .qs file (see hexdump.h).
#include "hexdump.h"

#include <cinttypes>
#include <cstdio>
#include <map>

#include "qs/inspect.h"
#include "qs/qs.h"

namespace qs::vectors {

namespace {

class Dumper {
public:
    explicit Dumper(const Bytes& file) : mFile(file) {}

    // Bytes [mPos, mPos + n) on lines of at most 16, the annotation on the first line.
    void field(size_t n, const std::string& note) {
        bool first = true;
        while (n > 0) {
            const size_t k = std::min<size_t>(n, 16);
            line(k, first ? note : std::string());
            n -= k;
            first = false;
        }
    }
    void padTo(uint64_t offset) {
        if (offset > mPos) field(size_t(offset - mPos), "padding (zero) to offset " + std::to_string(offset));
    }
    size_t pos() const { return mPos; }
    const std::string& text() const { return mOut; }

private:
    void line(size_t k, const std::string& note) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%08zx", mPos);
        std::string hex;
        for (size_t i = 0; i < k; ++i) {
            char byte[4];
            std::snprintf(byte, sizeof byte, "%02x ", mFile.at(mPos + i));
            hex += byte;
        }
        hex.resize(48, ' ');
        std::string text = std::string(buf) + "  " + hex + "  " + note;
        while (text.back() == ' ') text.pop_back();
        mOut += text + '\n';
        mPos += k;
    }
    const Bytes& mFile;
    size_t mPos = 0;
    std::string mOut;
};

std::string hex64(uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
    return buf;
}
std::string hex32(uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08" PRIx32, v);
    return buf;
}

// The library's codec table; "?" for an id it does not know.
std::string codecName(uint8_t c) { return qs::findCodec(c) ? qs::findCodec(c)->name : "?"; }


}  // namespace

std::string annotatedHexDump(const Bytes& file) {
    ReadOptions ro;
    ro.checkInvariant = true;
    auto loaded = readMemory(file, ro);
    if (!loaded) throw std::runtime_error("cannot dump an invalid file: " + loaded.status().toString());
    const QuadStack& q = *loaded;
    const auto& s = q.sections();
    Dumper d(file);
    const uint32_t count = rd32(file, kOffSectionCount);
    d.field(8, "Magic_Number: 89 'Q' 'S' 'T' 'K' CR LF SUB");
    d.field(2, "Version_Major = " + std::to_string(rd32(file, 8) & 0xFFFF));
    d.field(2, "Version_Minor = " + std::to_string(rd32(file, 10) & 0xFFFF));
    d.field(4, "Header_Flags = " + hex32(rd32(file, kOffHeaderFlags)) + " (bit 0 Has_Nodata)");
    d.field(4, "Width = " + std::to_string(q.dims().w));
    d.field(4, "Height = " + std::to_string(q.dims().h));
    d.field(4, "Depth = " + std::to_string(q.dims().d));
    d.field(1, "Attribute_Type = " + std::to_string(unsigned(q.type())) + " (" + std::string(attrTypeName(q.type())) +
                   ")");
    d.field(3, "Reserved");
    d.field(4, "Nodata_Value = " + std::to_string(rd32(file, kOffNodata)));
    d.field(4, "Section_Count = " + std::to_string(count));
    d.field(8, "Directory_Offset = 64");
    d.field(8, "File_Size = " + std::to_string(rd64(file, kOffFileSize)));
    d.field(8, "Header_Checksum = " + hex64(rd64(file, kOffHeaderChecksum)));
    struct Entry {
        uint32_t id;
        uint64_t offset, size;
    };
    std::vector<Entry> entries;
    for (uint32_t i = 0; i < count; ++i) {
        const size_t e = d.pos();
        const Entry en{rd32(file, e), rd64(file, e + 8), rd64(file, e + 16)};
        entries.push_back(en);
        const std::string pre = "[" + std::to_string(i) + "] ";
        d.field(4, pre + "Section_Id = '" + sectionName(en.id) + "'");
        d.field(4, pre + "Section_Flags = " + std::to_string(rd32(file, e + 4)) +
                       ((rd32(file, e + 4) & kSectionFlagRequired) ? " (required)" : " (optional)"));
        d.field(8, pre + "Section_Offset = " + std::to_string(en.offset));
        d.field(8, pre + "Section_Size = " + std::to_string(en.size));
        d.field(8, pre + "Section_Checksum = " + hex64(rd64(file, e + 24)));
    }
    const auto domains = heightfieldDomains(q);
    for (const Entry& en : entries) {
        d.padTo(en.offset);
        const std::string name = sectionName(en.id);
        if (en.id == kSectionTree) {
            for (size_t i = 0; i < s.nodes.size(); ++i)
                d.field(8, "TREE Node " + std::to_string(i) + (i + 1 == s.nodes.size() ? " (sentinel)" : "") +
                               ": First_Child = " + std::to_string(s.nodes[i].firstChild) +
                               ", First_Interval = " + std::to_string(s.nodes[i].firstInterval));
        } else if (en.id == kSectionGstacks) {
            for (size_t i = 0; i < s.intervals.size(); ++i) {
                const auto& iv = s.intervals[i];
                const std::string attr =
                    iv.attr == layout::kWildcard ? "0xffffffff (wildcard)" : std::to_string(iv.attr);
                const std::string top = (iv.top & layout::kInlineTop)
                                            ? hex32(iv.top) + " (inline height " +
                                                  std::to_string(iv.top & layout::kMaxInlineHeight) + ")"
                                            : std::to_string(iv.top) + " (heightfield " + std::to_string(iv.top) + ")";
                d.field(8, "GSTK Interval " + std::to_string(i) + ": Attr = " + attr + ", Top = " + top);
            }
        } else if (en.id == kSectionHfDirectory) {
            for (size_t i = 0; i < s.heightfields.size(); ++i) {
                const auto& r = s.heightfields[i];
                const bool sentinel = i + 1 == s.heightfields.size();
                d.field(16, "HDIR Heightfield " + std::to_string(i) + (sentinel ? " (sentinel)" : "") +
                                ": Codec = " + std::to_string(r.codec) +
                                (sentinel ? "" : " (" + codecName(r.codec) + ")") +
                                ", Depth = " + std::to_string(r.depth) + ", Param = " + std::to_string(r.param) +
                                ", Flags = " + std::to_string(r.flags) + ", Base = " + std::to_string(r.base) +
                                ", Offset = " + std::to_string(r.offset));
            }
        } else if (en.id == kSectionHfData) {
            for (uint32_t i = 0; i + 1 < s.heightfields.size(); ++i) {
                const auto& r = s.heightfields[i];
                const uint64_t size = s.heightfields[i + 1].offset - r.offset;
                const layout::Rect dom = domains.at(i);
                const uint32_t bytes = r.codec == 2 ? 2 : r.codec == 3 ? 4 : 0;
                if (bytes == 0 || size == 0) {
                    d.field(size_t(size), "HDAT heightfield " + std::to_string(i) + " payload");
                    continue;
                }
                uint64_t used = 0;
                for (uint32_t y = 0; y < dom.h; ++y) {
                    std::string stored, heights;
                    for (uint32_t x = 0; x < dom.w; ++x) {
                        const size_t at = size_t(en.offset + r.offset) + (size_t(y) * dom.w + x) * bytes;
                        const uint32_t v = bytes == 2 ? (rd32(file, at) & 0xFFFF) : rd32(file, at);
                        stored += (x ? " " : "") + std::to_string(v);
                        heights += (x ? " " : "") + std::to_string(bytes == 2 ? r.base + v : v);
                    }
                    const std::string values =
                        bytes == 2 ? stored + " + Base " + std::to_string(r.base) + " = heights " + heights : heights;
                    d.field(size_t(dom.w) * bytes, "HDAT heightfield " + std::to_string(i) + " (" + codecName(r.codec) +
                                                       ") row y = " + std::to_string(y) + ": " + values);
                    used += uint64_t(dom.w) * bytes;
                }
                if (size > used) d.field(size_t(size - used), "HDAT heightfield " + std::to_string(i) + " padding (zero)");
            }
        } else if (en.id == kSectionPalette) {
            for (size_t i = 0; i < s.palette.size(); ++i)
                d.field(4, "PALT Palette[" + std::to_string(i) + "] = " + std::to_string(s.palette[i]));
        } else {
            d.field(size_t(en.size), name + " section bytes");
        }
    }
    return d.text();
}

}  // namespace qs::vectors
