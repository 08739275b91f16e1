/* fpeg: SHA-256 as specified in FIPS PUB 180-4, "Secure Hash Standard"
 * (NIST, August 2015), sections 4.1.2 (functions), 4.2.2 (constants),
 * 5.1.1 (padding), 5.3.3 (initial hash value) and 6.2.2 (computation).
 * Written for spec-file provenance; byte order is handled explicitly, so the
 * digest does not depend on the host's endianness. */
#include "sha256.h"

#include <string.h>

/* 4.2.2: the first 32 bits of the fractional parts of the cube roots of the
 * first 64 primes. */
static const uint32_t fpeg_sha256_k[64] = {
    0x428a2f98u, 0x71374491u, 0xb5c0fbcfu, 0xe9b5dba5u, 0x3956c25bu,
    0x59f111f1u, 0x923f82a4u, 0xab1c5ed5u, 0xd807aa98u, 0x12835b01u,
    0x243185beu, 0x550c7dc3u, 0x72be5d74u, 0x80deb1feu, 0x9bdc06a7u,
    0xc19bf174u, 0xe49b69c1u, 0xefbe4786u, 0x0fc19dc6u, 0x240ca1ccu,
    0x2de92c6fu, 0x4a7484aau, 0x5cb0a9dcu, 0x76f988dau, 0x983e5152u,
    0xa831c66du, 0xb00327c8u, 0xbf597fc7u, 0xc6e00bf3u, 0xd5a79147u,
    0x06ca6351u, 0x14292967u, 0x27b70a85u, 0x2e1b2138u, 0x4d2c6dfcu,
    0x53380d13u, 0x650a7354u, 0x766a0abbu, 0x81c2c92eu, 0x92722c85u,
    0xa2bfe8a1u, 0xa81a664bu, 0xc24b8b70u, 0xc76c51a3u, 0xd192e819u,
    0xd6990624u, 0xf40e3585u, 0x106aa070u, 0x19a4c116u, 0x1e376c08u,
    0x2748774cu, 0x34b0bcb5u, 0x391c0cb3u, 0x4ed8aa4au, 0x5b9cca4fu,
    0x682e6ff3u, 0x748f82eeu, 0x78a5636fu, 0x84c87814u, 0x8cc70208u,
    0x90befffau, 0xa4506cebu, 0xbef9a3f7u, 0xc67178f2u,
};

/* 5.3.3: the first 32 bits of the fractional parts of the square roots of
 * the first 8 primes. */
static const uint32_t fpeg_sha256_h0[8] = {
    0x6a09e667u, 0xbb67ae85u, 0x3c6ef372u, 0xa54ff53au,
    0x510e527fu, 0x9b05688cu, 0x1f83d9abu, 0x5be0cd19u,
};

static uint32_t fpeg_rotr(uint32_t x, unsigned n)
{
    return (x >> n) | (x << (32u - n));
}

/* 6.2.2: one 512-bit block. */
static void fpeg_sha256_block(uint32_t h[8], const unsigned char *p)
{
    uint32_t w[64], a, b, c, d, e, f, g, hh;
    for (int t = 0; t < 16; t++)
        w[t] = (uint32_t)p[4 * t] << 24 | (uint32_t)p[4 * t + 1] << 16 |
               (uint32_t)p[4 * t + 2] << 8 | (uint32_t)p[4 * t + 3];
    for (int t = 16; t < 64; t++) {
        uint32_t s0 = fpeg_rotr(w[t - 15], 7) ^ fpeg_rotr(w[t - 15], 18) ^
                      (w[t - 15] >> 3);
        uint32_t s1 = fpeg_rotr(w[t - 2], 17) ^ fpeg_rotr(w[t - 2], 19) ^
                      (w[t - 2] >> 10);
        w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    a = h[0], b = h[1], c = h[2], d = h[3];
    e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int t = 0; t < 64; t++) {
        uint32_t S1 = fpeg_rotr(e, 6) ^ fpeg_rotr(e, 11) ^ fpeg_rotr(e, 25);
        uint32_t ch = (e & f) ^ (~e & g);
        uint32_t t1 = hh + S1 + ch + fpeg_sha256_k[t] + w[t];
        uint32_t S0 = fpeg_rotr(a, 2) ^ fpeg_rotr(a, 13) ^ fpeg_rotr(a, 22);
        uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
        uint32_t t2 = S0 + maj;
        hh = g;
        g = f;
        f = e;
        e = d + t1;
        d = c;
        c = b;
        b = a;
        a = t1 + t2;
    }
    h[0] += a, h[1] += b, h[2] += c, h[3] += d;
    h[4] += e, h[5] += f, h[6] += g, h[7] += hh;
}

void fpeg_sha256_init(fpeg_sha256_ctx *c)
{
    memcpy(c->h, fpeg_sha256_h0, sizeof c->h);
    c->nbytes = 0;
    c->nbuf = 0;
}

void fpeg_sha256_update(fpeg_sha256_ctx *c, const void *data, size_t len)
{
    const unsigned char *p = data;
    c->nbytes += len;
    if (c->nbuf > 0) {
        size_t take = 64 - c->nbuf;
        if (take > len)
            take = len;
        memcpy(c->buf + c->nbuf, p, take);
        c->nbuf += take;
        p += take;
        len -= take;
        if (c->nbuf < 64)
            return;
        fpeg_sha256_block(c->h, c->buf);
        c->nbuf = 0;
    }
    for (; len >= 64; p += 64, len -= 64)
        fpeg_sha256_block(c->h, p);
    if (len > 0) {
        memcpy(c->buf, p, len);
        c->nbuf = len;
    }
}

void fpeg_sha256_final(fpeg_sha256_ctx *c,
                       unsigned char out[FPEG_SHA256_DIGEST_LEN])
{
    /* 5.1.1: a 1 bit, zeros to 448 mod 512, then the bit length (64 bits,
     * big-endian). */
    uint64_t bits = c->nbytes * 8u;
    unsigned char pad[72];
    size_t npad = (c->nbuf < 56 ? 56 : 120) - c->nbuf;
    memset(pad, 0, sizeof pad);
    pad[0] = 0x80;
    for (int i = 0; i < 8; i++)
        pad[npad + (size_t)i] = (unsigned char)(bits >> (56 - 8 * i));
    fpeg_sha256_update(c, pad, npad + 8);
    for (int i = 0; i < 8; i++) {
        out[4 * i] = (unsigned char)(c->h[i] >> 24);
        out[4 * i + 1] = (unsigned char)(c->h[i] >> 16);
        out[4 * i + 2] = (unsigned char)(c->h[i] >> 8);
        out[4 * i + 3] = (unsigned char)c->h[i];
    }
    fpeg_sha256_init(c);
}

void fpeg_sha256_to_hex(const unsigned char digest[FPEG_SHA256_DIGEST_LEN],
                        char hex[FPEG_SHA256_HEX_LEN])
{
    static const char digits[] = "0123456789abcdef";
    for (int i = 0; i < FPEG_SHA256_DIGEST_LEN; i++) {
        hex[2 * i] = digits[digest[i] >> 4];
        hex[2 * i + 1] = digits[digest[i] & 15];
    }
    hex[2 * FPEG_SHA256_DIGEST_LEN] = '\0';
}

void fpeg_sha256_hex(const void *data, size_t len,
                     char hex[FPEG_SHA256_HEX_LEN])
{
    fpeg_sha256_ctx c;
    unsigned char d[FPEG_SHA256_DIGEST_LEN];
    fpeg_sha256_init(&c);
    fpeg_sha256_update(&c, data, len);
    fpeg_sha256_final(&c, d);
    fpeg_sha256_to_hex(d, hex);
}
