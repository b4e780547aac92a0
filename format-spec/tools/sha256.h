// SHA-256 (OpenSSL libcrypto, EVP_sha256) of a byte string as 64 lowercase hex digits:
// the hash the vector manifests give for each decoded volume. Shared by qs_make_vectors
// and tests/format.
#pragma once

#include <openssl/evp.h>

#include <cstddef>
#include <cstdio>
#include <string>

namespace qs::vectors {

// Empty when libcrypto fails (it does not for SHA-256 in memory).
inline std::string sha256Hex(const void* data, size_t size) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_Digest(data, size, md, &len, EVP_sha256(), nullptr) != 1) return {};
    std::string hex;
    for (unsigned i = 0; i < len; ++i) {
        char buf[3];
        std::snprintf(buf, sizeof buf, "%02x", md[i]);
        hex += buf;
    }
    return hex;
}

}  // namespace qs::vectors
