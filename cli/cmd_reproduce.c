/* ssaoval reproduce: an image made again from its own record
 * (ssaoval.reproduce), after checking that what made it is still here: the
 * same scene files and, for SSAO, the same shaders. Then the two images are
 * compared pixel for pixel: identical is exit 0, any difference exit 1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_record.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "image.h"
#include "ssao.h"
#include "ssao_pipe.h"

static const char help[] =
    "usage: ssaoval reproduce FILE.exr -o OUT.exr\n"
    "Re-runs the command FILE.exr records (ssaoval.reproduce: render, reference or preview)\n"
    "into OUT.exr, after checking that the scene's files (ssaoval.scene_hash) and, for SSAO,\n"
    "the shaders (ssaoval.shader_hash) are the ones that made it (exit 2 if not). Then says\n"
    "whether every channel's pixels are identical (exit 0) or not (exit 1, naming the first\n"
    "channel that differs, how many pixels and by how much). Only OUT.exr (and its JSON) is\n"
    "written: outputs the record names (--png, --phong-png) are dropped, and a record that\n"
    "asks for more work than a sweep's largest points is refused.\n";

/* The value of flag in words (--pipe F or --pipe=F), or NULL. */
static const char *word_value(char **words, int n, const char *flag)
{
    size_t len = strlen(flag);
    for (int i = 0; i < n; i++)
        if (strncmp(words[i], flag, len) == 0 && (words[i][len] == '=' || !words[i][len]))
            return words[i][len] == '=' ? words[i] + len + 1 : i + 1 < n ? words[i + 1] : "";
    return NULL;
}

/* A record's pipe file and every shader it runs must be the ones that made
 * the image (ssaoval.pipe_hash, ssaoval.ao_fragment_hash): the built-in
 * shaders' hash says nothing of a user's, and running a shader a record
 * only names is running a stranger's code. 0, or -1 with err set. */
static int check_pipe(const image *was, const char *file, char **words, int n, ao_error *err)
{
    const char *pipe = word_value(words, n, "--pipe");
    if (!pipe)
        return 0;
    const char *was_pipe = image_get_meta(was, META_PIPE_HASH),
               *was_frag = image_get_meta(was, META_AO_FRAGMENT_HASH);
    char now[20];
    size_t size = 0;
    char *text = fs_read_all(pipe, FS_MAX_CONFIG, &size, err);
    if (!text)
        return -1;
    snprintf(now, sizeof now, "%016llx",
             (unsigned long long)scene_hash_bytes(SCENE_HASH_SEED, text, size));
    ssao_pipe sp;
    int rc = 0;
    if (!was_pipe || strcmp(was_pipe, now) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %s: the pipe file is not the one that made it "
                     "(ssaoval.pipe_hash %s, now %s)", file, pipe, was_pipe ? was_pipe : "none recorded",
                     now);
        rc = -1;
    } else if (ssao_pipe_parse(text, pipe, &sp, err) != 0) {
        rc = -1;
    }
    for (int i = 0; rc == 0 && i < sp.pass_count; i++) {
        if (!sp.passes[i].fragment[0])
            continue;
        snprintf(now, sizeof now, "%016llx",
                 (unsigned long long)scene_hash_file(SCENE_HASH_SEED, sp.passes[i].fragment));
        if (!was_frag || strcmp(was_frag, now) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: %s: the AO shader is not the one that made it "
                         "(ssaoval.ao_fragment_hash %s, now %s)", file, sp.passes[i].fragment,
                         was_frag ? was_frag : "none recorded", now);
            rc = -1;
        }
    }
    free(text);
    return rc;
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
    while ((opt = cli_getopt_long(argc, argv, "o:h", opts)) != -1) {
        switch (opt) {
        case 'o': out = optarg; break;
        case 'h': fputs(help, stdout); return CLI_OK;
        default: return cli_unknown_flag("reproduce");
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
                                               cli_record_words(buf, words, MAX_WORDS))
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
    if (!err.code)
        check_pipe(was, file, words, n, &err);
    if (err.code) {
        image_destroy(was);
        return cli_fail(&err);
    }
    /* The recorded command, with this output alone; timings left out. */
    char o[] = "-o", repro[] = "--reproducible";
    char **args = words + 1;
    int wc = cli_record_filter(args, n - 1, file, &err);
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
