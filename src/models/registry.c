/* The table of model types, made from FPEG_MODEL_LIST (include/fpeg/
 * engine.h): adding a model is its file src/models/<name>.c, ending in
 * `const fpeg_model_type fpeg_model_<name>`, and one line in that list. */
#include "engine/model.h"

#define FPEG_X(id, name) extern const fpeg_model_type fpeg_model_##name;
FPEG_MODEL_LIST(FPEG_X)
#undef FPEG_X

static const fpeg_model_type *const model_types[] = {
#define FPEG_X(id, name) [FPEG_MODEL_##id] = &fpeg_model_##name,
    FPEG_MODEL_LIST(FPEG_X)
#undef FPEG_X
};

const fpeg_model_type *fpeg_model_type_get(fpeg_model m)
{
    if ((int)m < 0 || m >= FPEG_MODEL_COUNT)
        return NULL;
    return model_types[m];
}

int fpeg_model_variant(const fpeg_model_type *t, const fpeg_params *p,
                       const fpeg_derived *d, const fpeg_integrator *in)
{
    int v = t->variant ? t->variant(p, d, in) : 0;
    return v >= 0 && v < t->nkernels ? v : 0;
}

int fpeg_model_variant_raw(const fpeg_model_type *t, const fpeg_params *p,
                           const fpeg_integrator *in)
{
    if (!t->variant || t->nkernels <= 1)
        return 0;
    fpeg_params q = *p;
    fpeg_derived d;
    if (fpeg_params_resolve(&q, NULL, 0) != 0)
        return 0;
    fpeg_derived_compute(&q, &d);
    return fpeg_model_variant(t, &q, &d, in);
}

/* Outputs some model defines for itself; the others are common to all. */
static int own_output(int id)
{
    for (int m = 0; m < FPEG_MODEL_COUNT; m++) {
        const int *o = model_types[m]->own_outputs;
        for (; o && *o >= 0; o++)
            if (*o == id)
                return 1;
    }
    return 0;
}

int fpeg_output_defined(fpeg_model m, fpeg_output_id id)
{
    const fpeg_model_type *t = fpeg_model_type_get(m);
    if (!t || (int)id < 0 || id >= FPEG_OUT_COUNT)
        return 0;
    if (!own_output(id))
        return 1;
    for (const int *o = t->own_outputs; o && *o >= 0; o++)
        if (*o == (int)id)
            return 1;
    return 0;
}
