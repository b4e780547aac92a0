// QuadStack — explicit little-endian serialisation helpers (never memcpy of a struct
// whose layout is not static_assert-ed).
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qs/status.h"

static_assert(std::endian::native == std::endian::little,
              "QuadStack files are little-endian and used in place: big-endian hosts are not supported");

namespace qs::detail {

class ByteWriter {
public:
    explicit ByteWriter(std::vector<uint8_t>& out) : mOut(out) {}
    void u8(uint8_t v) { mOut.push_back(v); }
    void u16(uint16_t v) { put(&v, 2); }
    void u32(uint32_t v) { put(&v, 4); }
    void u64(uint64_t v) { put(&v, 8); }
    void f64(double v) { put(&v, 8); }
    void bytes(const void* p, size_t n) { put(p, n); }
    // u32 length then the bytes.
    void string(std::string_view s) {
        u32(uint32_t(s.size()));
        put(s.data(), s.size());
    }
    void padTo(size_t alignment) {
        while (mOut.size() % alignment) mOut.push_back(0);
    }
    size_t size() const { return mOut.size(); }

private:
    void put(const void* p, size_t n) {
        const auto* b = static_cast<const uint8_t*>(p);
        mOut.insert(mOut.end(), b, b + n);
    }
    std::vector<uint8_t>& mOut;
};

// Bounds-checked reader: every read states what it reads, and a short buffer gives a
// kTruncated error naming the field and offset.
class ByteReader {
public:
    ByteReader(std::span<const uint8_t> data, std::string what, uint64_t baseOffset = 0)
        : mData(data), mWhat(std::move(what)), mBase(baseOffset) {}

    Status u8(uint8_t& v, const char* field) { return get(&v, 1, field); }
    Status u16(uint16_t& v, const char* field) { return get(&v, 2, field); }
    Status u32(uint32_t& v, const char* field) { return get(&v, 4, field); }
    Status u64(uint64_t& v, const char* field) { return get(&v, 8, field); }
    Status f64(double& v, const char* field) { return get(&v, 8, field); }
    Status string(std::string& s, const char* field) {
        uint32_t n = 0;
        QS_RETURN_IF_ERROR(u32(n, field));
        if (n > remaining())
            return error(field, "length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) +
                                    " bytes left");
        s.assign(reinterpret_cast<const char*>(mData.data() + mPos), n);
        mPos += n;
        return Status::ok();
    }
    size_t remaining() const { return mData.size() - mPos; }
    size_t position() const { return mPos; }
    Status error(const char* field, const std::string& what) const {
        return {ErrorCode::kCorrupt, mWhat + ", field " + field + " at offset " + std::to_string(mBase + mPos) +
                                         ": " + what};
    }

private:
    Status get(void* p, size_t n, const char* field) {
        if (n > remaining())
            return {ErrorCode::kTruncated, mWhat + ", field " + field + " at offset " + std::to_string(mBase + mPos) +
                                               ": needs " + std::to_string(n) + " bytes, " +
                                               std::to_string(remaining()) + " left"};
        std::memcpy(p, mData.data() + mPos, n);
        mPos += n;
        return Status::ok();
    }
    std::span<const uint8_t> mData;
    std::string mWhat;
    uint64_t mBase;
    size_t mPos = 0;
};

}  // namespace qs::detail
