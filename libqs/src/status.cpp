#include "qs/status.h"

#include <string>

namespace qs {

std::string_view errorCodeName(ErrorCode code) {
    switch (code) {
        case ErrorCode::kOk: return "ok";
        case ErrorCode::kInvalidArgument: return "invalid-argument";
        case ErrorCode::kIoError: return "io-error";
        case ErrorCode::kBadMagic: return "bad-magic";
        case ErrorCode::kUnsupportedVersion: return "unsupported-version";
        case ErrorCode::kTruncated: return "truncated";
        case ErrorCode::kChecksumMismatch: return "checksum-mismatch";
        case ErrorCode::kCorrupt: return "corrupt";
        case ErrorCode::kLimitExceeded: return "limit-exceeded";
        case ErrorCode::kUnknownRequiredSection: return "unknown-required-section";
        case ErrorCode::kInvariantViolation: return "invariant-violation";
        case ErrorCode::kTreeCycle: return "tree-cycle";
        case ErrorCode::kUnknownCodec: return "unknown-codec";
        case ErrorCode::kOutOfRange: return "out-of-range";
        case ErrorCode::kUnsupported: return "unsupported";
        case ErrorCode::kParseError: return "parse-error";
        case ErrorCode::kDimsOverflow: return "dims-overflow";
        case ErrorCode::kOutOfMemory: return "out-of-memory";
        case ErrorCode::kNotFound: return "not-found";
    }
    return "unknown";
}

std::string Status::toString() const {
    if (isOk()) return "ok";
    std::string s(errorCodeName(mCode));
    s += " (" + std::to_string(static_cast<int>(mCode)) + "): " + mMessage;
    return s;
}

Status Status::withContext(std::string_view context) const {
    if (isOk()) return *this;
    return Status(mCode, std::string(context) + mMessage);
}

}  // namespace qs
