/* Names of models, statuses and outputs, generated from the X-macro lists in
 * include/fpeg/engine.h so the strings cannot drift from the enums. */
#include <string.h>

#include "fpeg/engine.h"

static const char *const model_names[] = {
#define FPEG_X(id, name) #name,
    FPEG_MODEL_LIST(FPEG_X)
#undef FPEG_X
};

const char *fpeg_model_str(fpeg_model m)
{
    if ((int)m < 0 || m >= FPEG_MODEL_COUNT)
        return "unknown";
    return model_names[m];
}

int fpeg_model_find(const char *name)
{
    for (int i = 0; i < FPEG_MODEL_COUNT; i++)
        if (name && strcmp(name, model_names[i]) == 0)
            return i;
    return -1;
}

static const char *const status_names[] = {
#define FPEG_X(id, num, name) [num] = name,
    FPEG_STATUS_LIST(FPEG_X)
#undef FPEG_X
};

const char *fpeg_status_str(fpeg_status s)
{
    if ((int)s < 0 || s >= FPEG_STATUS_COUNT)
        return "unknown";
    return status_names[s];
}

int fpeg_status_find(const char *name)
{
    for (int i = 0; i < FPEG_STATUS_COUNT; i++)
        if (name && strcmp(name, status_names[i]) == 0)
            return i;
    return -1;
}

static const fpeg_output_info output_table[] = {
#define FPEG_X(name, dim, lname) {#name, FPEG_DIM_##dim, lname},
    FPEG_OUTPUT_LIST(FPEG_X)
#undef FPEG_X
};

const fpeg_output_info *fpeg_output_info_get(fpeg_output_id id)
{
    if ((int)id < 0 || id >= FPEG_OUT_COUNT)
        return NULL;
    return &output_table[id];
}

int fpeg_output_find(const char *name)
{
    for (int i = 0; i < FPEG_OUT_COUNT; i++)
        if (name && strcmp(name, output_table[i].name) == 0)
            return i;
    return -1;
}

const char *fpeg_version(void)
{
    return FPEG_VERSION_STRING;
}

const char *fpeg_git_describe(void)
{
    return FPEG_GIT_DESCRIBE_STRING;
}
