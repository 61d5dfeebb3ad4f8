/* ssao_method: the table of the AO pass's estimators, one entry each.
 *
 * A method is what estimates AO from the depth buffer: the design's SSAO
 * (a hemisphere kernel), HBAO, GTAO, Alchemy AO. Its entry says everything
 * the rest of the suite needs of it: its name, its fragment shader, and per
 * parameter the sweep key (also the render flag --KEY, the image header
 * ssaoval.KEY and the key of a result's settings), the range, the default,
 * the value in the converged twin and its tag in a point's id. The CLI's
 * flags and help, a sweep's axes, ids and labels, converged twins, cache
 * keys, provenance, reproduce, the report and the benchmark read the table:
 * a new method is one entry here and one shader (ssao/README.md, "Adding a
 * method").
 *
 * The order of SSAO_METHODS is a file format: plan.json, the points'
 * records and cache keys store a method's index. A new method goes last.
 *
 * "Method" is the estimator alone; what draws a point's image (the built-in
 * renderer with a method, a user shader, a command) is its renderer
 * (runner/README.md).
 */
#ifndef SSAO_METHOD_H
#define SSAO_METHOD_H

/* The AO pass's estimator: an index into SSAO_METHODS (stored in files:
 * a new one goes last, before the count). */
typedef enum ssao_method {
    SSAO_METHOD_SSAO = 0,
    SSAO_METHOD_HBAO = 1,
    SSAO_METHOD_GTAO = 2,
    SSAO_METHOD_ALCHEMY = 3,
    SSAO_METHOD_COUNT
} ssao_method;
/* The most parameters a method has. */
#define SSAO_METHOD_MAX_PARAMS 6

typedef enum ssao_param_type {
    SSAO_PARAM_REAL = 0, /* a float uniform */
    SSAO_PARAM_INT = 1,  /* a count: an int uniform */
    SSAO_PARAM_RANGE = 2 /* the range check's name ("smooth", "hard", "off"): an int uniform */
} ssao_param_type;

typedef struct ssao_param {
    const char *key;       /* sweep key, flag (--KEY, '_' as '-'), header ssaoval.KEY */
    const char *tag;       /* its part of a point's id: "k" -> "k20"; "" = the value alone */
    int late;              /* in the id after radius, noise and blur (ids as they were) */
    const char *uniform;   /* the AO pass's uniform */
    ssao_param_type type;
    double min, max;       /* what a flag and a sweep accept, inclusive */
    double def;            /* the method's default */
    double converged;      /* a sample count's value in the converged twin; 0: held at the
                            * method's default (not a count) */
    const char *scene_alias; /* the name a scene's "params" gives it when not its key */
    const char *help;      /* one line for the render help */
} ssao_param;

typedef struct ssao_method_info {
    const char *name;      /* "ssao": --method, ssao.method, ssaoval.method */
    const char *id_prefix; /* a point id's start: "" (the design's SSAO), "hbao-" */
    const char *title;     /* what it is, and where it comes from */
    const char *fragment;  /* the AO pass's built-in fragment shader (ssao/shaders/) */
    const char *prelude;   /* a shared source compiled in front of it, or NULL */
    int kernel;            /* its first parameter sizes the hemisphere kernel (the design's
                            * SSAO): the false-occlusion remedies are its */
    int param_count;
    ssao_param param[SSAO_METHOD_MAX_PARAMS];
    /* The AO pass's texture fetches per pixel besides the depth, normal and
     * noise reads every method makes, of its parameters' values. */
    double (*samples)(const double *v);
    /* What the seed decides: random_kernel, its samples are drawn from the
     * seed (every setting varies with it); otherwise only the 4x4 rotation
     * noise is, and with the noise off every seed draws the same image. */
    int random_kernel;
    /* The typical spread of its error over seeds, as a fraction of the
     * error: the median over the default sweep's settings (6 seeds,
     * reports/README.md, "Seeds"). A one-seed sweep, which cannot measure
     * it, holds its ties to this. */
    double seed_spread;
} ssao_method_info;

extern const ssao_method_info SSAO_METHODS[SSAO_METHOD_COUNT];

/* The entry of a method; NULL when m is none. */
const ssao_method_info *ssao_method_get(ssao_method m);
/* "ssao", "hbao", "gtao", "alchemy"; "?" for none. */
const char *ssao_method_name(ssao_method m);
int ssao_method_from_name(const char *name, ssao_method *out);
/* "ssao, hbao, gtao, alchemy": for help texts and errors. */
const char *ssao_method_names(void);
/* Every method's setting keys, each once, in table order ("kernel",
 * "range_check", "bias", "directions", "steps", ...): what a result's
 * settings, results.csv and a gate's select may hold. Returns the count. */
#define SSAO_SETTING_KEYS_MAX (SSAO_METHOD_COUNT * SSAO_METHOD_MAX_PARAMS)
int ssao_method_setting_keys(const char *out[SSAO_SETTING_KEYS_MAX]);
/* The index of a method's parameter of this key, or -1. */
int ssao_method_param(ssao_method m, const char *key);

/* A setting's flag: "--range-check" of the key "range_check". */
void ssao_param_flag(const char *key, char *out, int size);
/* A parameter's value as text: "%d" for counts, the name for a range
 * check, "%g" (or %.17g with exact) otherwise. */
void ssao_param_format(const ssao_param *p, double v, int exact, char *out, int size);
/* Reads a parameter's value from text (a flag's argument): 0, or -1 with
 * `why` saying what it must be. */
int ssao_param_parse(const ssao_param *p, const char *text, double *v, char *why, int size);
/* 0 when v is one of the parameter's values, else -1 with `why`. */
int ssao_param_check(const ssao_param *p, double v, char *why, int size);

#endif
