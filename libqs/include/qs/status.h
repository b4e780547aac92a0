// QuadStack — error handling.
//
// Library code never throws across its API, never prints and never terminates the
// process: every fallible function returns a Status or an Expected<T>. An error has a
// stable numbered ErrorCode (numbers are part of the public contract and of the file
// format's test vectors: never renumber, only append) and a message with context
// (file, offset, field, what was expected).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace qs {

// Stable error codes. The numeric values are normative (format-spec/quadstack-format.md
// lists them) and are checked by the invalid test vectors.
enum class ErrorCode : int {
    kOk = 0,
    kInvalidArgument = 1,   // a caller-supplied value is out of its domain
    kIoError = 2,           // open/read/write/rename/mmap failed
    kBadMagic = 3,          // not a QuadStack file
    kUnsupportedVersion = 4,  // major version newer than this reader
    kTruncated = 5,         // file or section shorter than its declared size
    kChecksumMismatch = 6,  // a section's checksum does not match its bytes
    kCorrupt = 7,           // a structural field is out of range or inconsistent
    kLimitExceeded = 8,     // a reader limit (dims, nodes, bytes) was exceeded
    kUnknownRequiredSection = 9,  // a section marked required that this reader lacks
    kInvariantViolation = 10,     // full validation: tops not ordered / not ending at d, or mipmap texels wrong
    kTreeCycle = 11,        // a child link that does not point forward
    kUnknownCodec = 12,     // heightfield codec id not known to this reader
    kOutOfRange = 13,       // query coordinates outside the volume
    kUnsupported = 14,      // a valid request this build cannot serve
    kParseError = 15,       // malformed text input (JSON, CLI arguments, WKT, CSV)
    kDimsOverflow = 16,     // dimensions whose product overflows 64 bits or limits
    kOutOfMemory = 17,      // an allocation failed
    kNotFound = 18,         // a named thing (variable, grid, attribute) does not exist
};

// Short stable name of a code, e.g. "checksum-mismatch".
std::string_view errorCodeName(ErrorCode code);

class [[nodiscard]] Status {
public:
    Status() = default;
    Status(ErrorCode code, std::string message) : mCode(code), mMessage(std::move(message)) {}

    static Status ok() { return {}; }

    bool isOk() const { return mCode == ErrorCode::kOk; }
    explicit operator bool() const { return isOk(); }
    ErrorCode code() const { return mCode; }
    const std::string& message() const { return mMessage; }

    // "checksum-mismatch (6): section 'tree' at offset 192: ..."
    std::string toString() const;

    // Prepends context ("reading 'a.qs': ") to the message; keeps the code.
    Status withContext(std::string_view context) const;

private:
    ErrorCode mCode = ErrorCode::kOk;
    std::string mMessage;
};

// A value or an error (std::expected is C++23; this is the subset we need).
template <typename T>
class [[nodiscard]] Expected {
public:
    Expected(T value) : mData(std::move(value)) {}  // NOLINT: implicit by design
    Expected(Status status) : mData(std::move(status)) {}  // NOLINT
    Expected(ErrorCode code, std::string message) : mData(Status(code, std::move(message))) {}

    bool hasValue() const { return mData.index() == 0; }
    explicit operator bool() const { return hasValue(); }

    T& value() & { return std::get<0>(mData); }
    const T& value() const& { return std::get<0>(mData); }
    T&& value() && { return std::get<0>(std::move(mData)); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    // The error; Status::ok() when a value is held.
    Status status() const { return hasValue() ? Status::ok() : std::get<1>(mData); }

private:
    std::variant<T, Status> mData;
};

}  // namespace qs

// Propagation helpers in the style of Draco's RETURN_IF_ERROR.
#define QS_CONCAT_INNER(a, b) a##b
#define QS_CONCAT(a, b) QS_CONCAT_INNER(a, b)

#define QS_RETURN_IF_ERROR(expr)                         \
    do {                                                 \
        ::qs::Status qs_status_tmp_ = (expr);            \
        if (!qs_status_tmp_.isOk()) return qs_status_tmp_; \
    } while (0)

#define QS_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
    auto tmp = (expr);                           \
    if (!tmp.hasValue()) return tmp.status();    \
    lhs = std::move(tmp).value()

#define QS_ASSIGN_OR_RETURN(lhs, expr) \
    QS_ASSIGN_OR_RETURN_IMPL(QS_CONCAT(qs_expected_tmp_, __LINE__), lhs, expr)
