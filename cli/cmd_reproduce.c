/* ssaoval reproduce: an image made again from its own record
 * (ssaoval.reproduce), after checking that what made it is still here: the
 * same scene files and, for SSAO, the same shaders. Then the two images are
 * compared pixel for pixel: identical is exit 0, any difference exit 1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "image.h"
#include "ssao.h"

static const char help[] =
    "usage: ssaoval reproduce FILE.exr -o OUT.exr\n"
    "Re-runs the command FILE.exr records (ssaoval.reproduce: render, reference or preview)\n"
    "into OUT.exr, after checking that the scene's files (ssaoval.scene_hash) and, for SSAO,\n"
    "the shaders (ssaoval.shader_hash) are the ones that made it (exit 2 if not). Then says\n"
    "whether every channel's pixels are identical (exit 0) or not (exit 1, naming the first\n"
    "channel that differs, how many pixels and by how much). Only OUT.exr (and its JSON) is\n"
    "written: outputs the record names (--png, --phong-png) are dropped, and a record that\n"
    "asks for more work than a sweep's largest points is refused.\n";

#define MAX_WORDS 96

/* Splits a command as esc_shell quotes it: words separated by spaces, each
 * plain or '...' parts joined by \' (no other shell syntax is accepted, so
 * nothing in a record can do more than name arguments). Returns the count,
 * or -1. Words point into buf (a copy of cmd, modified). */
static int split_words(char *buf, char **words, int max)
{
    int n = 0;
    char *r = buf, *w = buf;
    while (*r) {
        while (*r == ' ')
            r++;
        if (!*r)
            break;
        if (n == max)
            return -1;
        words[n++] = w;
        while (*r && *r != ' ') {
            if (*r == '\'') {
                for (r++; *r && *r != '\''; r++)
                    *w++ = *r;
                if (*r != '\'')
                    return -1; /* unclosed */
                r++;
            } else if (r[0] == '\\' && r[1] == '\'') {
                *w++ = '\'';
                r += 2;
            } else if (strchr("\"\\$`;&|<>()*?[]#~{}!\t\n", *r)) {
                return -1; /* shell syntax esc_shell never writes */
            } else {
                *w++ = *r++;
            }
        }
        if (*r)
            r++;
        *w++ = '\0';
    }
    return n;
}

/* The recorded words that name outputs (dropped: reproduce writes -o
 * alone, never a path a received file chose) or timings (dropped: the
 * run is --reproducible), each followed by its value. */
static const char *const DROPPED[] = {"-o", "--output", "--png", "--phong-png", "--repeat", NULL};

/* The most work a record may ask for (README, "Input from someone else"):
 * pixels x kernel samples (SSAO) or pixels x samples per pixel (the
 * reference). A sweep's default points are far below: 640x360 at kernel
 * 512 is 1.2e8 fetches, a reference of 1024 spp 2.4e8 rays. */
#define REPRODUCE_MAX_FETCHES 8.6e9
#define REPRODUCE_MAX_RAYS 2.2e9

/* The word a (its name: len bytes, before any '=') is the flag name. */
static int flag_is(const char *a, size_t len, const char *name)
{
    return strlen(name) == len && strncmp(a, name, len) == 0;
}

/* Drops DROPPED from the words in place and checks the work they ask for:
 * the pixels times the most samples a pixel takes (the method's, by its
 * table: SSAO's kernel, HBAO's directions x steps, ...; the reference's
 * samples); the new count, or -1 with err set. */
typedef struct pending_settings {
    int n;
    const char *key[SSAO_SETTING_KEYS_MAX];
    double v[SSAO_SETTING_KEYS_MAX];
} pending_settings;

static void pending_set(pending_settings *p, const char *key, double v)
{
    for (int i = 0; i < p->n; i++)
        if (strcmp(p->key[i], key) == 0) {
            p->v[i] = v;
            return;
        }
    if (p->n < SSAO_SETTING_KEYS_MAX)
        p->key[p->n] = key, p->v[p->n++] = v;
}

static int filter_words(char **args, int n, const char *file, ao_error *err)
{
    pending_settings pend = {0}, *pending = &pend;
    int w = 0, width = 640, height = 360;
    double samples = 1;
    ssao_desc d = {0}; /* the method's settings the words give */
    for (int i = 0; i < n; i++) {
        char *a = args[i], *eq = strchr(a, '=');
        size_t len = eq ? (size_t)(eq - a) : strlen(a);
        int dropped = 0;
        for (int k = 0; DROPPED[k] && !dropped; k++)
            dropped = flag_is(a, len, DROPPED[k]);
        const char *value = eq ? eq + 1 : i + 1 < n ? args[i + 1] : "";
        int takes_next = !eq && a[0] == '-' && i + 1 < n && args[i + 1][0] != '-';
        if (flag_is(a, len, "--size") && sscanf(value, "%dx%d", &width, &height) != 2)
            width = height = 0;
        if (flag_is(a, len, "--spp") || flag_is(a, len, "--max-spp"))
            samples = fmax(samples, atof(value));
        if (flag_is(a, len, "--method") && ssao_method_from_name(value, &d.method) != 0)
            d.method = SSAO_METHOD_SSAO;
        for (int m = 0; m < SSAO_METHOD_COUNT; m++)
            for (int k = 0; k < SSAO_METHODS[m].param_count; k++) {
                char flag[48];
                ssao_param_flag(SSAO_METHODS[m].param[k].key, flag, (int)sizeof flag);
                if (flag_is(a, len, flag) && SSAO_METHODS[m].param[k].type != SSAO_PARAM_RANGE)
                    pending_set(pending, SSAO_METHODS[m].param[k].key, atof(value));
            }
        if (dropped) {
            i += takes_next;
            continue;
        }
        args[w++] = a;
    }
    /* The words' settings onto the method they name (in any order). */
    for (int k = 0; k < pending->n; k++)
        ssao_desc_set(&d, pending->key[k], pending->v[k]);
    samples = fmax(samples, ssao_desc_samples(&d));
    int reference = strcmp(args[0], "reference") == 0;
    if (reference && samples == 1)
        samples = 1024; /* --stderr's default max_spp */
    double work = (double)width * height * samples, most = reference ? REPRODUCE_MAX_RAYS
                                                                   : REPRODUCE_MAX_FETCHES;
    if (!(work <= most)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: ssaoval.reproduce: asks for %.3g %s (%dx%d, %g "
                     "samples), over the %.3g reproduce runs", file, work,
                     reference ? "rays" : "texel fetches", width, height, samples, most);
        return -1;
    }
    return w;
}

/* 0 when header key of a equals the same key of b (or b lacks it). */
static int same_meta(const image *a, const image *b, const char *key)
{
    const char *x = image_get_meta(a, key), *y = image_get_meta(b, key);
    return !x || !y || strcmp(x, y) == 0 ? 0 : -1;
}

/* Every channel of was, bit for bit (NaN equals NaN), in now; but the
 * view-space normals N.*, which the camera re-made from its printed flags
 * (look-from, look-at: a basis that rounds again, to 1e-16) may move by
 * float rounding near 0: they are allowed 1e-6, the AO, its error bars,
 * depth and mask none. */
static int compare_pixels(const image *was, const image *now, const char *path)
{
    if (was->width != now->width || was->height != now->height) {
        printf("differs: %s is %dx%d, the original %dx%d\n", path, now->width, now->height,
               was->width, was->height);
        return CLI_FAIL;
    }
    size_t n = (size_t)was->width * was->height;
    for (int c = 0; c < was->channel_count; c++) {
        const float *a = was->channels[c], *b = image_channel(now, was->names[c]);
        if (!b) {
            printf("differs: %s has no channel %s\n", path, was->names[c]);
            return CLI_FAIL;
        }
        double allowed = strncmp(was->names[c], "N.", 2) == 0 ? 1e-6 : 0;
        size_t diff = 0;
        double worst = 0;
        for (size_t i = 0; i < n; i++)
            if (memcmp(&a[i], &b[i], sizeof *a) != 0 && !(isnan(a[i]) && isnan(b[i])) &&
                !(fabs((double)a[i] - b[i]) <= allowed)) {
                diff++;
                worst = fmax(worst, fabs((double)a[i] - b[i]));
            }
        if (diff) {
            printf("differs: channel %s at %zu of %zu pixels, by up to %.9g\n", was->names[c],
                   diff, n, worst);
            return CLI_FAIL;
        }
    }
    printf("identical: %d channels of %dx%d pixels\n", was->channel_count, was->width,
           was->height);
    return CLI_OK;
}

int cmd_reproduce(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    const char *out = NULL;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:h", opts, NULL)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_usage_error("reproduce", "unknown flag");
        }
    }
    if (optind != argc - 1 || !out)
        return cli_usage_error("reproduce", "expected FILE.exr and -o OUT.exr");
    const char *file = argv[optind];
    ao_error err = {0};
    if (cli_check_outputs(out, NULL, NULL, &err) != 0)
        return cli_fail(&err);
    image *was = image_read(file, &err);
    if (!was)
        return cli_fail(&err);
    const char *rec = image_get_meta(was, META_REPRODUCE);
    char buf[8192];
    char *words[MAX_WORDS + 4];
    int n = rec && strlen(rec) < sizeof buf ? (snprintf(buf, sizeof buf, "%s", rec),
                                               split_words(buf, words, MAX_WORDS))
                                            : -1;
    int known = n >= 3 && strcmp(words[0], "ssaoval") == 0 &&
                (strcmp(words[1], "render") == 0 || strcmp(words[1], "reference") == 0 ||
                 strcmp(words[1], "preview") == 0);
    if (!known) {
        const char *by = image_get_meta(was, META_MADE_BY);
        ao_error_set(&err, AO_ERR_INPUT, "%s: ssaoval.reproduce: %s%s%s", file,
                     rec ? "not a command this ssaoval re-runs" : "none recorded",
                     by ? ": made by " : "", by ? by : "");
        image_destroy(was);
        return cli_fail(&err);
    }
    /* What made it must be what is here. */
    scene *s = scene_load(words[2], NULL, &err);
    char hash[20] = "";
    if (s)
        snprintf(hash, sizeof hash, "%016llx", (unsigned long long)s->content_hash);
    scene_destroy(s);
    const char *was_hash = image_get_meta(was, META_SCENE_HASH);
    char shader[20];
    snprintf(shader, sizeof shader, "%016llx", (unsigned long long)ssao_source_hash());
    const char *was_shader = image_get_meta(was, META_SHADER_HASH);
    /* A record without the hashes that prove what made it proves nothing. */
    if (!err.code && (!was_hash || (strcmp(words[1], "render") == 0 && !was_shader)))
        ao_error_set(&err, AO_ERR_INPUT, "%s: %s: none recorded, so nothing says the scene and "
                     "shaders are the ones that made it", file,
                     !was_hash ? META_SCENE_HASH : META_SHADER_HASH);
    if (!err.code && was_hash && strcmp(was_hash, hash) != 0)
        ao_error_set(&err, AO_ERR_INPUT, "%s: the scene's files changed since %s was made "
                     "(ssaoval.scene_hash %s, now %s)", words[2], file, was_hash, hash);
    if (!err.code && strcmp(words[1], "render") == 0 && was_shader &&
        strcmp(was_shader, shader) != 0)
        ao_error_set(&err, AO_ERR_INPUT, "%s: made by other SSAO shaders (ssaoval.shader_hash "
                     "%s, this build's %s)", file, was_shader, shader);
    if (err.code) {
        image_destroy(was);
        return cli_fail(&err);
    }
    /* The recorded command, with this output alone; timings left out. */
    char o[] = "-o", repro[] = "--reproducible";
    char **args = words + 1;
    int wc = filter_words(args, n - 1, file, &err);
    if (wc < 0) {
        image_destroy(was);
        return cli_fail(&err);
    }
    args[wc++] = o;
    args[wc++] = (char *)out;
    if (strcmp(words[1], "preview") != 0)
        args[wc++] = repro;
    args[wc] = NULL;
    fprintf(stderr, "ssaoval: reproduce: %s\n", rec);
    int rc = strcmp(args[0], "render") == 0      ? cmd_render(wc, args)
             : strcmp(args[0], "reference") == 0 ? cmd_reference(wc, args)
                                                 : cmd_preview(wc, args);
    image *now = rc == CLI_OK ? image_read(out, &err) : NULL;
    if (rc == CLI_OK && !now)
        rc = cli_fail(&err);
    if (now) {
        rc = compare_pixels(was, now, out);
        if (rc == CLI_OK && same_meta(was, now, META_SETTINGS_FLAGS) != 0) {
            printf("differs: the same pixels, but other settings in the header\n");
            rc = CLI_FAIL;
        }
    }
    image_destroy(now);
    image_destroy(was);
    return rc;
}
