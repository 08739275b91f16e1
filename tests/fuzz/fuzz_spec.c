/* Fuzz target: the spec parser (fpeg_spec_parse), both spec kinds. */
#include "fuzz.h"

#include <string.h>

#include "fpeg/spec.h"

int fpeg_fuzz_one(const unsigned char *data, size_t len)
{
    char err[512];
    fpeg_spec *s = fpeg_spec_parse((const char *)data, len, "<fuzz>", 0, err,
                                   sizeof err);
    if (!s) {
        /* Every refusal says something. */
        if (err[0] == '\0')
            __builtin_trap();
        return 0;
    }
    if (fpeg_spec_case_count(s) > 0) {
        fpeg_params p;
        fpeg_spec_case_params(s, fpeg_spec_case_count(s) - 1, &p);
    }
    fpeg_spec_destroy(s);
    return 0;
}
