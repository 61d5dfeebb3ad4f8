/* rtao_desc: the settings of the reference renderer and the names of its
 * channels, plain C (no Embree): the sweep, the report, the gate and
 * stability read references through these without linking Embree.
 */
#ifndef RTAO_DESC_H
#define RTAO_DESC_H

#include <stdint.h>

#include "image.h"

#define RTAO_MAX_RADII 16

typedef enum rtao_estimator {
    RTAO_COSINE = 0,    /* the AO integral (pbrt-v4, OSPRay, Cycles) */
    RTAO_UNIFORM = 1,   /* uniform hemisphere weighting */
    RTAO_OBSCURANCE = 2 /* cosine weighting, rho(d) = min(d / R, 1) */
} rtao_estimator;

typedef enum rtao_sampler {
    RTAO_SOBOL_OWEN = 0, /* low discrepancy (default) */
    RTAO_RANDOM = 1      /* independent uniform samples */
} rtao_sampler;

typedef enum rtao_normal {
    RTAO_NORMAL_FACE = 0,   /* geometric normal: what SSAO reconstructs */
    RTAO_NORMAL_SHADING = 1 /* interpolated vertex normal (needs normals) */
} rtao_normal;

/* The screen-space truth H (reference/README.md, "The screen-space truth"):
 * the same AO rays cast against only what a depth buffer of the view holds.
 * Its variants are the product of three lists, thickness-major; the first
 * of each list is the primary H. */
#define RTAO_SS_MAX_LIST 4
#define RTAO_SS_MAX_VARIANTS 16
#define RTAO_SS_MAX_GUARD 100 /* percent of the frame on each side */
typedef struct rtao_ss_desc {
    int on;                                  /* 0 = no screen-space truth */
    double thickness[RTAO_SS_MAX_LIST];      /* scene units; 0 or INFINITY -> inf (a height
                                              * field: all behind a visible surface solid) */
    int thickness_count;                     /* 0 -> one: inf */
    double guard_band[RTAO_SS_MAX_LIST];     /* percent wider on each side; 0 -> none */
    int guard_band_count;                    /* 0 -> one: 0 */
    int layers[RTAO_SS_MAX_LIST];            /* 1, or 2 (the second-nearest surface too) */
    int layers_count;                        /* 0 -> one: 1 */
    unsigned thickness_per_radius;           /* bit k: thickness[k] is a multiple of the view's
                                              * AO radius (a sweep's "0.5r"), resolved by the
                                              * sweep per view; the renderer refuses it */
} rtao_ss_desc;

/* One variant of H. */
typedef struct rtao_ss_variant {
    double thickness; /* INFINITY = inf */
    double guard_band;
    int layers;
} rtao_ss_variant;

/* The seed reference and a sweep's reference use when none is given. */
#define RTAO_DEFAULT_SEED 1

/* Zero means default for every field. */
typedef struct rtao_desc {
    double radii[RTAO_MAX_RADII]; /* world units, > 0 */
    int radius_count;             /* 0 -> primary rays only (depth, normals) */
    int spp;                      /* 0 -> 256 samples per pixel (rounded to replicates * 2^k) */
    double target_stderr;         /* 0 -> fixed spp; else double samples until below */
    int max_spp;                  /* 0 -> 16384: the cap with target_stderr, rounded down to
                                   * replicates * 2^k */
    int replicates;               /* 0 -> 8 blocks for the error bar (>= 2; bench part 5) */
    int pilot_spp;                /* 0 -> 64: the pilot pass with target_stderr */
    int no_exact;                 /* 1 = skip the proof of no occlusion (benchmarks compare) */
    int independent_replicates;   /* 1 = each replicate its own scramble (benchmarks compare);
                                   * 0: consecutive blocks of one scrambled sequence */
    uint32_t seed;                /* any value, 0 included; reference and a sweep
                                   * default to RTAO_DEFAULT_SEED */
    int threads;                  /* 0 -> all cores; the output does not depend on it */
    rtao_estimator estimator;
    rtao_sampler sampler;
    rtao_normal normal;
    rtao_ss_desc ss;              /* the screen-space truth's variants; off by default */
    int progress;                 /* 1 = progress bar (only on a terminal) */
    const char *progress_label;   /* its label; NULL = "reference" */
} rtao_desc;

rtao_desc rtao_desc_resolve(rtao_desc d);
/* The reference flags that give a resolved desc again ("--radius 0.5 --spp
 * 256 ..."), for the header's record of how to reproduce an image. */
void rtao_desc_flags(const rtao_desc *d, char *buf, int size);

/* The variants of a resolved desc's screen-space truth, in channel order
 * (thickness-major, then guard band, then layers); returns their count (0
 * when off). */
int rtao_ss_variants(const rtao_desc *d, rtao_ss_variant out[RTAO_SS_MAX_VARIANTS]);
/* Variant i's name, the prefix of its channels: "H0", "H1", ... in the
 * order of rtao_ss_variants (EXR channel names hold 31 characters: a name
 * that spelled out the settings would not fit beside a radius); the
 * header's ssaoval.screen_space says what each is. */
void rtao_ss_name(int i, char name[16]);
/* The channel names of variant index v at radius i: "H0.ao", "H0.stderr"
 * (".ao_r0.5" with several radii). */
void rtao_ss_channel_names_at(const rtao_desc *d, int v, int i, char ao[96], char se[96]);
/* The same for variant v by its settings; "" when v is not one of d's. */
void rtao_ss_channel_names(const rtao_desc *d, const rtao_ss_variant *v, int i, char ao[96],
                           char se[96]);
/* The flags that ask for these variants again (" --thickness inf,0.05
 * --guard-band 0,10 --layers 1,2", defaults filled in; "" when off): the
 * header's record, a sweep's cache key and its plans' comparison. Returns
 * the length written. */
int rtao_ss_flags(const rtao_ss_desc *ss, char *buf, int size);
/* The variants of vs[0..n) (in rtao_ss_variants' order) the error split
 * reads (metric.h): pick[0] the primary (the first), pick[1] the widest
 * guard band at the primary's thickness and layers (-1: none wider),
 * pick[2] that guard band with two layers where the primary has one (-1:
 * none). */
void rtao_ss_split_picks(const rtao_ss_variant *vs, int n, int pick[3]);
/* Checks a desc's screen-space lists (the count of variants, each value's
 * range); -1 with err naming the flag. */
int rtao_ss_check(const rtao_ss_desc *ss, char *err, int size);

/* The error-bar rule, as recorded in the EXR header. */
#define RTAO_STDERR_RULE                                                                     \
    "stderr 0 = proven unoccluded (point query); else replicate spread, error/stderr ~ "    \
    "Student t(replicates-1), floor 1/(2 n sqrt(replicates)); adaptive: pilot decides n, "   \
    "fresh samples estimate"

/* What the screen-space truth assumes, as recorded in the EXR header. */
#define RTAO_SS_RULE                                                                         \
    "the same AO rays against a depth buffer of the view (pixel centres, widened by the "    \
    "guard band): thickness inf = all behind the deepest held layer solid, a nearer layer "  \
    "a sheet; finite = every held layer a shell of that view depth; off-frame: empty"

/* The channel names of radius i: "ao"/"stderr" for one radius. */
void rtao_channel_names(const rtao_desc *d, int i, char ao[64], char se[64]);

/* The channel names of radius r in a reference image read back from disk
 * (from its "ssaoval.radii" header); "ao"/"stderr" when it has one radius
 * or none matches within 1e-9 relative. */
void rtao_channels_of(const image *ref, double r, char ao[64], char se[64]);

/* P(|t_nu| > x) for Student's t with nu degrees of freedom: the rate of
 * pixels beyond x standard errors that an image of replicates = nu + 1
 * claims at most (the tests, the benchmark and stability check it). */
double rtao_t_tail(double x, int nu);

#endif
