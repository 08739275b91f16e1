/* fpeg: names and descriptions of the library's result codes (error.h). */
#include "fpeg/error.h"

const char *fpeg_err_name(int code)
{
    switch (code) {
#define FPEG_X(id, num, text)                                                  \
    case num:                                                                  \
        return "FPEG_" #id;
        FPEG_ERROR_LIST(FPEG_X)
#undef FPEG_X
    default:
        return "FPEG_E?";
    }
}

const char *fpeg_strerror(int code)
{
    switch (code) {
#define FPEG_X(id, num, text)                                                  \
    case num:                                                                  \
        return text;
        FPEG_ERROR_LIST(FPEG_X)
#undef FPEG_X
    default:
        return "unknown error code";
    }
}
