/* sweep_own: a sweep's own renderers ("ssao.custom" shaders, "renderers"
 * commands): read, their files found and hashed (reports/README.md, "Your
 * own AO"). */
#include <ctype.h>
#include <dirent.h>
#include <float.h>
#include <limits.h>
#include <sys/stat.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fsutil.h"
#include "jsonout.h"
#include "ssao_pipe.h"
#include "metric.h"
#include "rng.h"
#include "rtao_desc.h"
#include "ssao_desc.h"
#include "strlist.h"
#include "sweep.h"
#include "build_id.h"
#include "image.h"
#include "version.h"

#include "sweep_internal.h"

/* ---- the sweep's own renderers ------------------------------------------ */

/* A name a renderer, a uniform or a parameter may have: a C (and GLSL)
 * identifier, which is safe in ids, file names, CSV and HTML as it is. */
int sweep_is_identifier(const char *s)
{
    if (!s[0] || strlen(s) >= SWEEP_NAME_MAX || !(isalpha((unsigned char)s[0]) || s[0] == '_'))
        return 0;
    for (const char *c = s; *c; c++)
        if (!isalnum((unsigned char)*c) && *c != '_')
            return 0;
    return 1;
}

/* A renderer block's parameters: a shader's "uniforms", a command's "params". */
const cJSON *sweep_renderer_params(const cJSON *block)
{
    const cJSON *u = cJSON_GetObjectItemCaseSensitive(block, "uniforms");
    return u ? u : cJSON_GetObjectItemCaseSensitive(block, "params");
}

/* "file": relative to the sweep file's folder; absolute in the plan. */
static int resolve_file(const cJSON *v, const char *base, const char *file, const char *where,
                        char *out, size_t size, ao_error *e)
{
    if (!cJSON_IsString(v) || !v->valuestring[0]) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a path", file, where);
        return -1;
    }
    char rel[2048], abs[PATH_MAX];
    snprintf(rel, sizeof rel, v->valuestring[0] == '/' ? "%s%s" : "%s/%s",
             v->valuestring[0] == '/' ? "" : base, v->valuestring);
    ao_error fe = {0};
    if (!realpath(rel, abs) || fs_check_regular(abs, FS_MAX_CONFIG, &fe) != 0 ||
        strlen(abs) >= size) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: cannot open '%s'", file, where, v->valuestring);
        return -1;
    }
    snprintf(out, size, "%s", abs);
    return 0;
}

/* A file a command names, into the renderer's hash: its bytes, or for a
 * large one (a program, not a script) its path, size and time. */
static uint64_t hash_named_file(uint64_t h, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return h;
    if (st.st_size <= (off_t)FS_MAX_CONFIG)
        return scene_hash_file(h, path);
    char id[1200];
    snprintf(id, sizeof id, "%s|%lld|%lld", path, (long long)st.st_size, (long long)st.st_mtime);
    return scene_hash_bytes(h, id, strlen(id));
}

/* The file execvp would run for a bare name: the first PATH entry that
 * has it, hashed as a named file is. */
static uint64_t hash_program(uint64_t h, const char *name)
{
    const char *path = getenv("PATH");
    char dirs[4096];
    snprintf(dirs, sizeof dirs, "%s", path ? path : "/usr/bin:/bin");
    for (char *save = NULL, *d = strtok_r(dirs, ":", &save); d; d = strtok_r(NULL, ":", &save)) {
        char full[PATH_MAX];
        snprintf(full, sizeof full, "%s/%s", d, name);
        if (access(full, X_OK) == 0)
            return hash_named_file(h, full);
    }
    return h;
}

/* A folder a command reads (its "inputs"), into the renderer's hash: every
 * regular file below it, in name order, by its path relative to the folder
 * and its bytes (hash_named_file); links are not followed. At most
 * INPUT_MAX_FILES files: a command's inputs are its scripts and data, not
 * a disk. Returns the hash, or sets *too_many. */
#define INPUT_MAX_FILES 10000
static int by_string(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static uint64_t hash_folder(uint64_t h, const char *dir, int depth, int *files, int *too_many)
{
    DIR *d = depth < 32 ? opendir(dir) : NULL;
    if (!d)
        return h;
    char **names = NULL;
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL && !*too_many;) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char **grown = n <= INPUT_MAX_FILES ? realloc(names, (size_t)(n + 1) * sizeof *names) : NULL;
        if (!grown || !(grown[n] = strdup(e->d_name))) {
            *too_many = 1; /* past the cap, or out of memory: refused either way */
            names = grown ? grown : names;
            break;
        }
        names = grown, n++;
    }
    closedir(d);
    if (n)
        qsort(names, (size_t)n, sizeof *names, by_string);
    for (int i = 0; i < n && !*too_many; i++) {
        char path[PATH_MAX];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        struct stat st;
        if (lstat(path, &st) != 0)
            continue;
        h = scene_hash_bytes(h, names[i], strlen(names[i]) + 1);
        if (S_ISDIR(st.st_mode))
            h = hash_folder(h, path, depth + 1, files, too_many);
        else if (S_ISREG(st.st_mode) && (*too_many = ++*files > INPUT_MAX_FILES) == 0)
            h = hash_named_file(h, path);
    }
    for (int i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return h;
}

/* "inputs": the files and folders a command reads that no word of it names
 * (a config, a data folder): hashed as its words' files are, so that an
 * edit renders its points again. Files named nowhere are not hashed. */
static uint64_t read_inputs(const cJSON *b, const char *base, const char *file, const char *where,
                            uint64_t h, ao_error *e)
{
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(b, "inputs");
    if (!in)
        return h;
    if (!cJSON_IsArray(in)) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs: expected a list of files and folders", file,
                     where);
        return h;
    }
    int i = 0;
    for (const cJSON *c = in->child; c; c = c->next, i++) {
        char path[PATH_MAX];
        struct stat st;
        if (!cJSON_IsString(c) || !c->valuestring[0]) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: expected a path", file, where, i);
            continue;
        }
        if (c->valuestring[0] == '/')
            snprintf(path, sizeof path, "%s", c->valuestring);
        else
            snprintf(path, sizeof path, "%s/%s", base, c->valuestring);
        if (stat(path, &st) != 0 || !(S_ISREG(st.st_mode) || S_ISDIR(st.st_mode))) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: %s: no such file or folder", file,
                         where, i, path);
            continue;
        }
        ao_error fe = {0};
        if (S_ISREG(st.st_mode) && fs_check_regular(path, (size_t)-1, &fe) != 0) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: %s", file, where, i, fe.msg);
            continue; /* a /proc entry: it would be read for ever */
        }
        h = scene_hash_bytes(h, c->valuestring, strlen(c->valuestring) + 1);
        int files = 0, too_many = 0;
        h = S_ISDIR(st.st_mode) ? hash_folder(h, path, 0, &files, &too_many) : hash_named_file(h, path);
        if (too_many)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.inputs[%d]: %s: more than %d files", file, where,
                         i, path, INPUT_MAX_FILES);
    }
    return h;
}

static void read_shader(sweep_renderer *r, const cJSON *b, const char *base, const char *file,
                        const char *where, ao_error *e)
{
    char w[160];
    const cJSON *frag = cJSON_GetObjectItemCaseSensitive(b, "fragment");
    const cJSON *pipe = cJSON_GetObjectItemCaseSensitive(b, "pipe");
    if (!frag == !pipe) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: give \"fragment\" (your AO pass's shader) or "
                     "\"pipe\" (a pipe file whose ao pass runs it), one of them", file, where);
        return;
    }
    uint64_t h = SCENE_HASH_SEED;
    if (frag) {
        snprintf(w, sizeof w, "%s.fragment", where);
        if (resolve_file(frag, base, file, w, r->fragment, sizeof r->fragment, e) == 0)
            h = scene_hash_file(scene_hash_bytes(h, "fragment", 8), r->fragment);
    } else {
        snprintf(w, sizeof w, "%s.pipe", where);
        if (resolve_file(pipe, base, file, w, r->pipe, sizeof r->pipe, e) != 0)
            return;
        /* The pipe and every shader it names: an edit to either is another
         * renderer. */
        h = scene_hash_file(scene_hash_bytes(h, "pipe", 4), r->pipe);
        char *text = fs_read_all(r->pipe, FS_MAX_CONFIG, NULL, NULL);
        ssao_pipe sp;
        ao_error pe = {0};
        if (!text || ssao_pipe_parse(text, r->pipe, &sp, &pe) != 0) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: %s", file, w, pe.msg[0] ? pe.msg : "unreadable");
        } else {
            int user = 0;
            for (int i = 0; i < sp.pass_count; i++)
                if (sp.passes[i].fragment[0])
                    h = scene_hash_file(h, sp.passes[i].fragment), user = 1;
            if (!user)
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: no pass of the pipe runs a shader of yours "
                             "(fragment=FILE): it is the built-in ssao", file, w);
        }
        free(text);
    }
    snprintf(r->source_hash, sizeof r->source_hash, "%016llx", (unsigned long long)h);
}

/* Every {NAME} of a word one the runner fills in: a placeholder or one of
 * the renderer's parameters (a typo would reach the command as it is). */
static void check_placeholders(const sweep_renderer *r, const char *word, const char *file,
                               const char *where, const char *key, ao_error *e)
{
    static const char *const known[] = {SWEEP_PLACEHOLDERS};
    for (const char *c = strchr(word, '{'); c; c = strchr(c + 1, '{')) {
        size_t n = strcspn(c + 1, "}");
        if (c[1 + n] != '}') {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: '%s': a '{' without its '}'", file, where,
                         key, word);
            return;
        }
        int ok = 0;
        for (size_t i = 0; i < sizeof known / sizeof *known && !ok; i++)
            ok = strlen(known[i]) == n && strncmp(c + 1, known[i], n) == 0;
        for (int i = 0; i < r->param_count && !ok; i++)
            ok = strlen(r->params[i]) == n && strncmp(c + 1, r->params[i], n) == 0;
        if (!ok)
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: {%.*s}: not a placeholder (reports/README.md, "
                         "\"Your own AO\") or one of its params", file, where, key, (int)n, c + 1);
    }
}

static void read_command(sweep_renderer *r, const cJSON *b, const char *base, const char *file,
                         const char *where, ao_error *e)
{
    char w[160];
    const cJSON *cmd = cJSON_GetObjectItemCaseSensitive(b, "command");
    int n = cJSON_IsArray(cmd) ? cJSON_GetArraySize(cmd) : 0;
    if (n < 1 || n > SWEEP_MAX_ARGS) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.command: expected a list of 1 to %d words (no "
                     "shell: each word is one argument)", file, where, SWEEP_MAX_ARGS);
        return;
    }
    uint64_t h = SCENE_HASH_SEED;
    int i = 0;
    for (const cJSON *c = cmd->child; c; c = c->next, i++) {
        if (!cJSON_IsString(c) || !c->valuestring[0] || strlen(c->valuestring) >= sizeof r->argv[0]) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s.command[%d]: expected a word of 1 to %zu "
                         "characters", file, where, i, sizeof r->argv[0] - 1);
            continue;
        }
        /* "./x" and "../x" are the sweep file's neighbours, as its scenes are. */
        const char *word = c->valuestring;
        if (strncmp(word, "./", 2) == 0 || strncmp(word, "../", 3) == 0)
            snprintf(r->argv[i], sizeof r->argv[i], "%s/%s", base, word);
        else
            snprintf(r->argv[i], sizeof r->argv[i], "%s", word);
        h = scene_hash_bytes(h, r->argv[i], strlen(r->argv[i]) + 1);
        h = hash_named_file(h, r->argv[i]);
        if (i == 0 && !strchr(r->argv[0], '/'))
            h = hash_program(h, r->argv[0]); /* the program PATH finds: another version, another renderer */
    }
    r->argc = n;
    static const struct { const char *key, *def; size_t off, size; } strs[] = {
        {"output", "{out}.exr", offsetof(sweep_renderer, output), sizeof r->output},
        {"channel", "R", offsetof(sweep_renderer, channel), sizeof r->channel},
        {"depth", "", offsetof(sweep_renderer, depth), sizeof r->depth},
        {"timing", "wall", offsetof(sweep_renderer, timing), sizeof r->timing}};
    for (size_t k = 0; k < sizeof strs / sizeof *strs; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(b, strs[k].key);
        char *dst = (char *)r + strs[k].off;
        snprintf(w, sizeof w, "%s.%s", where, strs[k].key);
        if (v && (!cJSON_IsString(v) || !v->valuestring[0] || strlen(v->valuestring) >= strs[k].size))
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a string", file, w);
        snprintf(dst, strs[k].size, "%s", cJSON_IsString(v) ? v->valuestring : strs[k].def);
    }
    for (int k = 0; k <= r->argc; k++)
        check_placeholders(r, k < r->argc ? r->argv[k] : r->output, file, where,
                           k < r->argc ? "command" : "output", e);
    /* The runner reads and then removes this file: it stays beside {out},
     * in the point's own folder, whatever the sweep file says. */
    if (strncmp(r->output, "{out}", 5) != 0 || strchr(r->output + 5, '/') ||
        strchr(r->output + 5, '{'))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.output: expected {out} and an ending (\"{out}.exr\", "
                     "\"{out}_ao.png\"): the image is read from the point's own folder", file, where);
    if (strcmp(r->timing, "wall") != 0 && strcmp(r->timing, "cpu") != 0 &&
        !((strncmp(r->timing, "header:", 7) == 0 || strncmp(r->timing, "json:", 5) == 0) &&
          strchr(r->timing, ':')[1]))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.timing: expected \"wall\", \"cpu\", \"header:KEY\" "
                     "or \"json:KEY\"", file, where);
    const cJSON *dec = cJSON_GetObjectItemCaseSensitive(b, "decode");
    if (dec && !(cJSON_IsString(dec) && (strcmp(dec->valuestring, "linear") == 0 ||
                                         strcmp(dec->valuestring, "srgb") == 0)))
        ao_error_add(e, AO_ERR_INPUT, "%s: %s.decode: expected \"linear\" or \"srgb\"", file, where);
    r->decode_srgb = dec && cJSON_IsString(dec) && strcmp(dec->valuestring, "srgb") == 0;
    r->timeout = SWEEP_COMMAND_TIMEOUT;
    const cJSON *to = cJSON_GetObjectItemCaseSensitive(b, "timeout");
    snprintf(w, sizeof w, "%s.timeout", where);
    if (to)
        jsonout_get_number(to, 0.1, 86400, 0, file, w, &r->timeout, e);
    const cJSON *rp = cJSON_GetObjectItemCaseSensitive(b, "repeat");
    double x;
    snprintf(w, sizeof w, "%s.repeat", where);
    if (rp && jsonout_get_number(rp, 1, 1000, 1, file, w, &x, e))
        r->repeat = (int)x;
    h = read_inputs(b, base, file, where, h, e);
    /* How it is read and timed is part of what it is. */
    char how[700];
    snprintf(how, sizeof how, "%s|%s|%d|%s|%s", r->output, r->channel, r->decode_srgb, r->timing,
             r->depth);
    h = scene_hash_bytes(h, how, strlen(how));
    snprintf(r->source_hash, sizeof r->source_hash, "%016llx", (unsigned long long)h);
}

/* "ssao.custom" (user shaders) and "renderers" (commands): each a method
 * of the sweep's own, its parameters' names in the order given. blocks[k]
 * gets renderer k's block, for its lists (read_method_axes). */
void sweep_read_own_renderers(sweep_plan *p, const cJSON *custom, const cJSON *cmds,
                               const char *base, const char *file, const cJSON **blocks,
                               ao_error *e)
{
    static const char *const shader_keys[] = {"fragment", "pipe", "uniforms", "grid", "converged",
                                              "kernel", "noise", "blur", "radius_scale", NULL};
    static const char *const command_keys[] = {"command", "output", "channel", "depth", "decode",
                                               "params", "grid", "converged", "timing",
                                               "timeout", "repeat", "radius_scale", "inputs",
                                               NULL};
    for (int kind = SWEEP_RENDERER_SHADER; kind <= SWEEP_RENDERER_COMMAND; kind++) {
        const cJSON *set = kind == SWEEP_RENDERER_SHADER ? custom : cmds;
        const char *setname = kind == SWEEP_RENDERER_SHADER ? "ssao.custom" : "renderers";
        if (!set)
            continue;
        if (!cJSON_IsObject(set)) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected an object of named methods", file, setname);
            continue;
        }
        for (const cJSON *b = set->child; b; b = b->next) {
            char where[96];
            snprintf(where, sizeof where, "%s.%.40s", setname, b->string);
            ssao_method m;
            int builtin = ssao_method_from_name(b->string, &m) == 0 || strcmp(b->string, "converged") == 0;
            for (int k = 0; k < p->renderer_count; k++)
                builtin |= strcmp(p->renderers[k].name, b->string) == 0;
            if (!sweep_is_identifier(b->string) || builtin) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected a new name of letters, digits and "
                             "'_' (not ssao, hbao, gtao, converged or one used already)", file, where);
                continue;
            }
            if (!cJSON_IsObject(b) ||
                !jsonout_check_keys(b, kind == SWEEP_RENDERER_SHADER ? shader_keys : command_keys,
                                    file, where, e))
                continue;
            if (p->renderer_count == SWEEP_MAX_RENDERERS) {
                ao_error_add(e, AO_ERR_INPUT, "%s: %s: more than %d methods of the sweep's own",
                             file, where, SWEEP_MAX_RENDERERS);
                return;
            }
            sweep_renderer *r = &p->renderers[p->renderer_count];
            memset(r, 0, sizeof *r);
            snprintf(r->name, sizeof r->name, "%s", b->string);
            r->kind = (sweep_renderer_kind)kind;
            const cJSON *params = sweep_renderer_params(b);
            const char *pkey = kind == SWEEP_RENDERER_SHADER ? "uniforms" : "params";
            if (params && !cJSON_IsObject(params))
                ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: expected an object of lists", file,
                             where, pkey);
            for (const cJSON *u = cJSON_IsObject(params) ? params->child : NULL; u; u = u->next) {
                if (!sweep_is_identifier(u->string) || strncmp(u->string, "gl_", 3) == 0) {
                    ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s.%.40s: expected a name of letters, "
                                 "digits and '_'", file, where, pkey, u->string);
                    continue;
                }
                if (r->param_count == SWEEP_MAX_PARAMS) {
                    ao_error_add(e, AO_ERR_INPUT, "%s: %s.%s: more than %d", file, where, pkey,
                                 SWEEP_MAX_PARAMS);
                    break;
                }
                snprintf(r->params[r->param_count++], SWEEP_NAME_MAX, "%s", u->string);
            }
            if (kind == SWEEP_RENDERER_SHADER)
                read_shader(r, b, base, file, where, e);
            else
                read_command(r, b, base, file, where, e);
            blocks[p->renderer_count++] = b;
        }
    }
}

/* A renderer's defaults (each list's first value) and its "converged"
 * setting, once its lists are read. */
void sweep_read_renderer_converged(sweep_renderer *r, const cJSON *b, const axis *ax,
                                    const char *file, const char *where, ao_error *e)
{
    for (int k = 0; k < r->param_count; k++)
        r->defaults[k] = r->converged[k] = ax[AX_PARAM + k].v[0];
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(b, "converged");
    if (!c)
        return;
    char w[160];
    snprintf(w, sizeof w, "%s.converged", where);
    if (!cJSON_IsObject(c) || !c->child) {
        ao_error_add(e, AO_ERR_INPUT, "%s: %s: expected an object of the converged setting's "
                     "values", file, w);
        return;
    }
    r->has_converged = 1;
    for (const cJSON *v = c->child; v; v = v->next) {
        char wv[240];
        snprintf(wv, sizeof wv, "%s.%.40s", w, v->string);
        double x;
        if (r->kind == SWEEP_RENDERER_SHADER && strcmp(v->string, "kernel") == 0) {
            if (jsonout_get_number(v, 1, 65536, 1, file, wv, &x, e))
                r->converged_kernel = (int)x;
            continue;
        }
        int k = 0;
        while (k < r->param_count && strcmp(r->params[k], v->string) != 0)
            k++;
        if (k == r->param_count) {
            ao_error_add(e, AO_ERR_INPUT, "%s: %s: not one of its %s", file, wv,
                         r->kind == SWEEP_RENDERER_SHADER ? "uniforms (or kernel)" : "params");
            continue;
        }
        if (jsonout_get_number(v, -1e30, 1e30, 0, file, wv, &x, e))
            r->converged[k] = x, r->converged_given |= 1u << k;
    }
}

/* "ssao.method": the estimators to sweep (["ssao"] when absent); a block
 * "hbao" or "gtao" for a method not listed is an error, not ignored. */
