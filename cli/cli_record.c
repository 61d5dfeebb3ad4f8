/* cli_record: a record's words (cli_record.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_record.h"
#include "ssao_desc.h"
#include "ssao_method.h"

/* Splits a command as esc_shell quotes it: words separated by spaces, each
 * plain or '...' parts joined by \' (no other shell syntax is accepted, so
 * nothing in a record can do more than name arguments). Returns the count,
 * or -1. Words point into buf (a copy of cmd, modified). */
int cli_record_words(char *buf, char **words, int max)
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

/* The items of a comma-separated list ("inf,0.25": 2). */
static int list_items(const char *v)
{
    int n = 1;
    for (; *v; v++)
        n += *v == ',';
    return n;
}

int cli_record_filter(char **args, int n, const char *file, ao_error *err)
{
    pending_settings pend = {0}, *pending = &pend;
    int w = 0, width = 640, height = 360;
    double samples = 1;
    /* The screen-space truth's variants: each traces the view's rays
     * again, over a frame its guard band widens on each side. */
    int ss = 0, thick = 1, guards = 1, layers = 1;
    double guard = 0;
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
        if (flag_is(a, len, "--path")) {
            /* A path's frames each record their own command: a record of
             * many frames is none reproduce makes again as one image. */
            ao_error_set(err, AO_ERR_INPUT, "%s: ssaoval.reproduce: --path: a path's frames are "
                         "reproduced one at a time, from each frame's own record", file);
            return -1;
        }
        ss |= flag_is(a, len, "--screen-space");
        if (flag_is(a, len, "--thickness"))
            ss = 1, thick = list_items(value);
        if (flag_is(a, len, "--layers"))
            ss = 1, layers = list_items(value);
        if (flag_is(a, len, "--guard-band")) {
            ss = 1, guards = list_items(value);
            for (const char *g = value; g; g = strchr(g, ','), g = g ? g + 1 : NULL)
                guard = fmax(guard, fmin(atof(g), 100));
        }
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
    double widen = (1 + 2 * guard / 100) * (1 + 2 * guard / 100);
    double passes = 1 + (ss ? (double)thick * guards * layers * widen : 0);
    double work = (double)width * height * samples * passes,
           most = reference ? REPRODUCE_MAX_RAYS : REPRODUCE_MAX_FETCHES;
    if (!(work <= most)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: ssaoval.reproduce: asks for %.3g %s (%dx%d, %g "
                     "samples, %g passes), over the %.3g reproduce runs", file, work,
                     reference ? "rays" : "texel fetches", width, height, samples, passes, most);
        return -1;
    }
    return w;
}

