/* fpeg: SHA-256 (FIPS 180-4), for provenance digests of spec files.
 * Private to the library; not part of the public API. */
#ifndef FPEG_SHA256_H
#define FPEG_SHA256_H

#include <stddef.h>
#include <stdint.h>

#define FPEG_SHA256_DIGEST_LEN 32
#define FPEG_SHA256_HEX_LEN    65 /* 64 hex digits and the NUL */

typedef struct {
    uint32_t h[8];         /* running hash value H(i) */
    uint64_t nbytes;       /* message length so far */
    unsigned char buf[64]; /* partial block */
    size_t nbuf;           /* bytes in buf */
} fpeg_sha256_ctx;

void fpeg_sha256_init(fpeg_sha256_ctx *c);
void fpeg_sha256_update(fpeg_sha256_ctx *c, const void *data, size_t len);
/* Pads, writes the 32-byte digest and leaves c re-initialised. */
void fpeg_sha256_final(fpeg_sha256_ctx *c,
                       unsigned char out[FPEG_SHA256_DIGEST_LEN]);
/* One-shot: lower-case hex digest of data, NUL-terminated. */
void fpeg_sha256_hex(const void *data, size_t len,
                     char hex[FPEG_SHA256_HEX_LEN]);
/* Lower-case hex of a digest. */
void fpeg_sha256_to_hex(const unsigned char digest[FPEG_SHA256_DIGEST_LEN],
                        char hex[FPEG_SHA256_HEX_LEN]);

#endif
