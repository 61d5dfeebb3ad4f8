#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "rng.h"
#include "image.h"
#include "escape.h"
#include "fsutil.h"
#include "meta_keys.h"

int cli_fail(const ao_error *err)
{
    /* Messages name files, scenes and values from outside: one line, with
     * no control character that a terminal or a CI log would obey. */
    fputs("ssaoval: ", stderr);
    esc_terminal(stderr, err->msg);
    fputs("\n", stderr);
    return err->code == AO_ERR_INPUT ? CLI_USAGE : CLI_FAIL;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    fprintf(stderr, "ssaoval: %s: %s (see 'ssaoval %s --help')\n", cmd, buf, cmd);
    return CLI_USAGE;
}

int cli_parse_double(const char *flag, const char *arg, double *out, ao_error *err)
{
    char *end;
    double v = strtod(arg, &end);
    if (end == arg || *end != '\0' || !isfinite(v)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: '%s' is not a finite number", flag, arg);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_int(const char *flag, const char *arg, long lo, long hi, int *out, ao_error *err)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (end == arg || *end != '\0' || v < lo || v > hi) {
        ao_error_set(err, AO_ERR_INPUT, "%s: '%s' is not an integer in %ld..%ld", flag, arg, lo,
                     hi);
        return -1;
    }
    *out = (int)v;
    return 0;
}

int cli_parse_seed(const char *flag, const char *arg, uint32_t *out, ao_error *err)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(arg, &end, 10);
    if (end == arg || *end != '\0' || arg[0] == '-' || errno || v > (unsigned long long)RNG_SEED_MAX) {
        ao_error_set(err, AO_ERR_INPUT, "%s: '%s' is not an integer in 0..%.0f", flag, arg,
                     RNG_SEED_MAX);
        return -1;
    }
    *out = (uint32_t)v;
    return 0;
}

int cli_parse_list(const char *flag, const char *arg, double *out, int max, ao_error *err)
{
    int n = 0;
    const char *p = arg;
    for (;;) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v) || (*end != ',' && *end != '\0')) {
            ao_error_set(err, AO_ERR_INPUT, "%s: '%s' is not a comma-separated list of numbers",
                         flag, arg);
            return -1;
        }
        if (n == max) {
            ao_error_set(err, AO_ERR_INPUT, "%s: at most %d values", flag, max);
            return -1;
        }
        out[n++] = v;
        if (*end == '\0')
            return n;
        p = end + 1;
    }
}

int cli_camera_option(int opt, const char *arg, scene_camera_desc *cam, ao_error *err)
{
    switch (opt) {
    case CLI_OPT_CAMERA:
        cam->camera = arg;
        return 1;
    case CLI_OPT_LOOK_FROM:
        cam->has_look |= 1;
        return cli_parse_list("--look-from", arg, cam->look_from, 3, err) == 3
                   ? 1
                   : (ao_error_set(err, AO_ERR_INPUT, "--look-from: expected X,Y,Z"), -1);
    case CLI_OPT_LOOK_AT:
        cam->has_look |= 2;
        return cli_parse_list("--look-at", arg, cam->look_at, 3, err) == 3
                   ? 1
                   : (ao_error_set(err, AO_ERR_INPUT, "--look-at: expected X,Y,Z"), -1);
    case CLI_OPT_UP:
        cam->has_up = 1;
        return cli_parse_list("--up", arg, cam->up, 3, err) == 3
                   ? 1
                   : (ao_error_set(err, AO_ERR_INPUT, "--up: expected X,Y,Z"), -1);
    case CLI_OPT_YFOV:
        /* 0 means "the default" inside the desc: a 0 given here is refused,
         * never replaced. */
        if (cli_parse_double("--yfov", arg, &cam->yfov_deg, err) != 0)
            return -1;
        if (!(cam->yfov_deg > 0 && cam->yfov_deg < SCENE_MAX_YFOV_DEG)) {
            ao_error_set(err, AO_ERR_INPUT, "--yfov: %s is outside (0, 180) degrees", arg);
            return -1;
        }
        return 1;
    case CLI_OPT_AUTO_CAMERA:
        cam->auto_camera = 1;
        return 1;
    case CLI_OPT_SIZE: {
        /* Digits only, each side parsed with its range (sscanf's %d would
         * wrap 4294967336 to 40). */
        char *x = NULL, *end = NULL;
        errno = 0;
        long w = isdigit((unsigned char)arg[0]) ? strtol(arg, &x, 10) : 0;
        long h = x && *x == 'x' && isdigit((unsigned char)x[1]) ? strtol(x + 1, &end, 10) : 0;
        if (errno || !end || *end || w < 1 || h < 1 || w > IMAGE_MAX_SIDE || h > IMAGE_MAX_SIDE) {
            ao_error_set(err, AO_ERR_INPUT, "--size: '%s' is not WxH (1..%d)", arg, IMAGE_MAX_SIDE);
            return -1;
        }
        cam->width = (int)w, cam->height = (int)h;
        return 1;
    }
    case CLI_OPT_NEAR:
        if (cli_parse_double("--near", arg, &cam->znear, err) != 0)
            return -1;
        if (!(cam->znear > 0)) {
            ao_error_set(err, AO_ERR_INPUT, "--near: must be positive");
            return -1;
        }
        return 1;
    case CLI_OPT_FAR:
        if (cli_parse_double("--far", arg, &cam->zfar, err) != 0)
            return -1;
        if (!(cam->zfar > 0)) {
            ao_error_set(err, AO_ERR_INPUT, "--far: must be positive");
            return -1;
        }
        return 1;
    default:
        return 0;
    }
}

/* What the last refused flag was, for cli_unknown_flag. */
static char bad_flag[200];

static const struct option *long_option(const struct option *opts, const char *name, size_t len)
{
    for (; opts->name; opts++)
        if (strlen(opts->name) == len && strncmp(opts->name, name, len) == 0)
            return opts;
    return NULL;
}

/* Every flag of argv spelled out in full: getopt_long takes any unique
 * prefix ("--pn" for "--png"), and a record, a sweep's words or a script
 * that abbreviates means what the next flag added makes it mean. Values
 * are skipped as getopt_long would take them, so "--look-from -1,0,0"
 * is one flag. */
static int exact_flags(int argc, char **argv, const char *shortopts, const struct option *opts)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--") == 0)
            return 0;
        if (a[0] != '-' || a[1] == '\0')
            continue;
        if (a[1] == '-') {
            const char *eq = strchr(a + 2, '=');
            size_t len = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
            const struct option *o = long_option(opts, a + 2, len);
            if (!o) {
                snprintf(bad_flag, sizeof bad_flag, "unknown flag '%.*s' (flags are written in "
                         "full, never abbreviated)", (int)(len + 2 < 120 ? len + 2 : 120), a);
                return -1;
            }
            i += !eq && o->has_arg == required_argument;
            continue;
        }
        for (const char *c = a + 1; *c; c++) {
            const char *s = strchr(shortopts, *c);
            if (s && s[1] == ':') {
                i += c[1] == '\0';
                break;
            }
        }
    }
    return 0;
}

int cli_getopt_long(int argc, char **argv, const char *shortopts, const struct option *opts)
{
    opterr = 0; /* one line of ours names the flag (cli_unknown_flag) */
    if (optind <= 1 && exact_flags(argc, argv, shortopts, opts) != 0)
        return '?';
    int opt = getopt_long(argc, argv, shortopts, opts, NULL);
    if (opt == '?' || opt == ':') {
        const char *a = optind > 0 && optind <= argc ? argv[optind - 1] : "?";
        const char *eq = strchr(a, '=');
        size_t len = eq ? (size_t)(eq - a) : strlen(a);
        int known = strncmp(a, "--", 2) == 0 && long_option(opts, a + 2, len - 2);
        if (optopt && optopt < 256 && strchr(shortopts, optopt))
            snprintf(bad_flag, sizeof bad_flag, "-%c: needs a value", optopt);
        else if (known)
            snprintf(bad_flag, sizeof bad_flag, "%.*s: %s", (int)(len < 120 ? len : 120), a,
                     eq ? "takes no value" : "needs a value");
        else
            snprintf(bad_flag, sizeof bad_flag, "unknown flag '%.*s'", (int)(len < 120 ? len : 120), a);
    }
    return opt;
}

int cli_unknown_flag(const char *cmd)
{
    return cli_usage_error(cmd, "%s", bad_flag[0] ? bad_flag : "unknown flag");
}

int cli_getopt(int argc, char **argv, const struct option *opts, scene_camera_desc *cam,
               ao_error *err)
{
    for (;;) {
        int opt = cli_getopt_long(argc, argv, "o:h", opts);
        if (opt == -1)
            return -1;
        int r = cli_camera_option(opt, optarg, cam, err);
        if (r < 0)
            return CLI_OPT_BAD;
        if (r == 0)
            return opt;
    }
}

int cli_camera_check(const scene_camera_desc *cam, ao_error *err)
{
    if (cam->has_look == 1 || cam->has_look == 2) {
        ao_error_set(err, AO_ERR_INPUT, "--look-from and --look-at go together");
        return -1;
    }
    int ways = (cam->has_look != 0) + (cam->camera != NULL) + (cam->auto_camera != 0);
    if (ways > 1) {
        ao_error_set(err, AO_ERR_INPUT,
                     "choose one of --camera, --look-from/--look-at and --auto-camera");
        return -1;
    }
    return 0;
}

void cli_field_to_flag(ao_error *err)
{
    /* The camera's fields, as scene_make_camera names them, and the flags
     * that set them. */
    static const struct { const char *field, *flag; } map[] = {
        {"camera: ", "--camera: "}, {"size: ", "--size: "}, {"yfov: ", "--yfov: "},
        {"look_from/look_at/up: ", "--look-from/--look-at/--up: "},
        {"near/far: ", "--near/--far: "}};
    if (!err)
        return;
    for (size_t i = 0; i < sizeof map / sizeof *map; i++) {
        size_t n = strlen(map[i].field);
        if (strncmp(err->msg, map[i].field, n) == 0) {
            char rest[sizeof err->msg];
            snprintf(rest, sizeof rest, "%s", err->msg + n);
            snprintf(err->msg, sizeof err->msg, "%s%s", map[i].flag, rest);
            return;
        }
    }
}

scene *cli_load_scene_camera(const char *path, const scene_load_desc *ld,
                             const scene_camera_desc *cd, camera *cam, ao_error *err)
{
    if (cli_camera_check(cd, err) != 0)
        return NULL;
    scene *s = scene_load(path, ld, err);
    if (!s)
        return NULL;
    int used_auto = 0;
    if (scene_make_camera(s, cd, cam, &used_auto, err) != 0) {
        cli_field_to_flag(err);
        ao_error_prefix(err, "%s: ", path);
        scene_destroy(s);
        return NULL;
    }
    if (used_auto)
        fprintf(stderr, "ssaoval: %s: notice: the scene has no camera; using --auto-camera\n",
                path);
    return s;
}

int cli_check_outputs(const char *exr, const char *png, const char *png2, ao_error *err)
{
    if (exr && (fs_check_ending(exr, ".exr", "EXR", err) != 0 || fs_check_writable(exr, err) != 0))
        return -1;
    const char *pngs[2] = {png, png2};
    for (int i = 0; i < 2; i++)
        if (pngs[i] && (fs_check_ending(pngs[i], ".png", "PNG", err) != 0 ||
                        fs_check_writable(pngs[i], err) != 0))
            return -1;
    return 0;
}

void cli_record_reproduce(image *img, const char *cmd, const char *scene_path)
{
    image_record_reproduce(img, cmd, scene_path);
}

const char *cli_number(char *buf, size_t size, const char *fmt, double v)
{
    if (isfinite(v))
        snprintf(buf, size, fmt, v);
    else
        snprintf(buf, size, "n/a");
    return buf;
}

/* Two recorded cameras agree when their words agree and their numbers
 * agree to 1e-9 (a camera rebuilt from its recorded flags differs in the
 * last bits of its basis, and renders the same pixels). */
static int same_camera(const char *a, const char *b)
{
    while (*a && *b) {
        char *ea, *eb;
        double x = strtod(a, &ea), y = strtod(b, &eb);
        if (ea != a && eb != b) {
            if (fabs(x - y) > 1e-9 * fmax(1.0, fmax(fabs(x), fabs(y))))
                return 0;
            a = ea, b = eb;
        } else if (ea != a || eb != b || *a != *b) {
            return 0;
        } else {
            a++, b++;
        }
    }
    return *a == *b;
}

/* Do the two images measure the same thing? Each key is checked when both
 * headers have it (images from other engines carry none). Returns 0, or -1
 * with err naming the key and both values. */
int cli_same_provenance(const image *t, const char *tp, const image *r, const char *rp, ao_error *err)
{
    static const struct { const char *key, *what; } keys[] = {
        {META_SCENE_HASH, "scene files (content hash)"},
        {META_CAMERA, "camera"}};
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++) {
        const char *a = image_get_meta(t, keys[i].key), *b = image_get_meta(r, keys[i].key);
        int differ = a && b && (i == 1 ? !same_camera(a, b) : strcmp(a, b) != 0);
        if (differ) {
            ao_error_set(err, AO_ERR_INPUT, "%s vs %s: %s differ (%s: %s; %s: %s); --force "
                         "compares them anyway", tp, rp, keys[i].what, keys[i].key, a, keys[i].key,
                         b);
            return -1;
        }
    }
    /* The test's radius must be one of the reference's. */
    const char *tr = image_get_meta(t, META_RADIUS), *rr = image_get_meta(r, META_RADII);
    if (tr && rr && rr[0]) {
        double want = atof(tr);
        int found = 0;
        for (const char *q = rr; q && *q;) {
            char *end;
            double v = strtod(q, &end);
            found |= fabs(v - want) <= 1e-6 * fabs(want);
            q = *end == ',' ? end + 1 : NULL;
        }
        if (!found) {
            ao_error_set(err, AO_ERR_INPUT, "%s vs %s: radius %s is not one of the reference's "
                         "(%s); --force compares them anyway", tp, rp, tr, rr);
            return -1;
        }
    }
    return 0;
}

