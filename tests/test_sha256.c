/* SHA-256 against the FIPS 180-4 / NIST CSVS example vectors, the padding
 * boundaries (55, 56, 63, 64, 65, 119, 120 bytes; digests from an independent
 * implementation, Python's hashlib) and incremental updates of every split. */
#include <string.h>

#include "sha256.h"
#include "testutil.h"

static void check_hex(const void *msg, size_t len, const char *want)
{
    char hex[FPEG_SHA256_HEX_LEN];
    fpeg_sha256_hex(msg, len, hex);
    CHECK(strcmp(hex, want) == 0, "len %zu: got %s, want %s", len, hex, want);
}

/* A message whose bytes are not all alike: (7 i + 3) mod 256. */
static void pattern(unsigned char *m, size_t n)
{
    for (size_t i = 0; i < n; i++)
        m[i] = (unsigned char)((7 * i + 3) & 255);
}

int main(void)
{
    static const struct {
        size_t n;
        const char *hex;
    } boundary[] = {
        {55,
         "e7313d333c272e639f790978283f9eb392e843d0f29b7016828bb1daa4aac70b"},
        {56,
         "4324d65f3c103567f5589c710bc08f8523f929a9272e3af36fc968e52abc6c27"},
        {63,
         "81c80242132f230c3bd41b3e63bbcff16107339549214a99614ff26664625055"},
        {64,
         "39e3d7b6b5d075d37d053ad89b24b41bef4f3c29760c84447cab3f3be1882241"},
        {65,
         "aacca6ff74fdbb296d165a45cecfa04e5127bc008770fbbdd48006f2d2fae95e"},
        {119,
         "9ce7368e4daf32341631b492e80359dc9f594b48453cd0dd5bf0b19279cc177e"},
        {120,
         "7836b787757e95e58b3ca5aec90b1b004e8deba1e50e9675af9cabf1a13a04b5"},
    };
    unsigned char m[130];
    fpeg_sha256_ctx c;
    unsigned char d[FPEG_SHA256_DIGEST_LEN];
    char hex[FPEG_SHA256_HEX_LEN], want[FPEG_SHA256_HEX_LEN];

    /* FIPS 180-4 examples (NIST "Cryptographic Standards and Guidelines:
     * Examples with Intermediate Values", SHA-256). */
    check_hex(
        "", 0,
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    check_hex(
        "abc", 3,
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    check_hex(
        "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq", 56,
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    check_hex(
        "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmn"
        "hijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu",
        112,
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");

    /* One million 'a', fed in uneven pieces (1000 x 999 + 1000). */
    {
        unsigned char a[1000];
        memset(a, 'a', sizeof a);
        fpeg_sha256_init(&c);
        for (int i = 0; i < 1000; i++)
            fpeg_sha256_update(&c, a, 999);
        fpeg_sha256_update(&c, a, 1000);
        fpeg_sha256_final(&c, d);
        fpeg_sha256_to_hex(d, hex);
        CHECK(strcmp(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e04"
                          "6d39ccc7112cd0") == 0,
              "million a: %s", hex);
    }

    pattern(m, sizeof m);
    for (size_t i = 0; i < sizeof boundary / sizeof boundary[0]; i++)
        check_hex(m, boundary[i].n, boundary[i].hex);

    /* Every two-piece split of a 130-byte message, and byte-at-a-time, give
     * the one-shot digest. */
    fpeg_sha256_hex(m, sizeof m, want);
    for (size_t cut = 0; cut <= sizeof m; cut++) {
        fpeg_sha256_init(&c);
        fpeg_sha256_update(&c, m, cut);
        fpeg_sha256_update(&c, m + cut, sizeof m - cut);
        fpeg_sha256_final(&c, d);
        fpeg_sha256_to_hex(d, hex);
        CHECK(strcmp(hex, want) == 0, "split at %zu: %s", cut, hex);
    }
    fpeg_sha256_init(&c);
    for (size_t i = 0; i < sizeof m; i++)
        fpeg_sha256_update(&c, m + i, 1);
    fpeg_sha256_final(&c, d);
    fpeg_sha256_to_hex(d, hex);
    CHECK(strcmp(hex, want) == 0, "bytewise: %s", hex);

    /* final() re-initialises: the context hashes "abc" afresh. */
    fpeg_sha256_update(&c, "abc", 3);
    fpeg_sha256_final(&c, d);
    fpeg_sha256_to_hex(d, hex);
    CHECK(strcmp(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff"
                      "61f20015ad") == 0,
          "reuse: %s", hex);

    return fpeg_test_finish("test_sha256");
}
