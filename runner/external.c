/* external: a command as a renderer; its runs, its images, its conventions. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "external.h"
#include "meta_keys.h"
#include "fsutil.h"
#include "jsonout.h"
#include "progress.h"
#include "rtao.h"
#include "ssao.h"
#include <sys/resource.h>

/* ---- placeholders ------------------------------------------------------- */

typedef struct ext_values {
    char names[32][SWEEP_NAME_MAX];
    char values[32][1024];
    int n;
} ext_values;

static void put(ext_values *v, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void put(ext_values *v, const char *name, const char *fmt, ...)
{
    if (v->n == 32)
        return;
    snprintf(v->names[v->n], sizeof v->names[0], "%s", name);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->values[v->n], sizeof v->values[0], fmt, ap);
    va_end(ap);
    v->n++;
}

static void put_matrix(ext_values *v, const char *name, const double m[16])
{
    char buf[1024];
    size_t n = 0;
    for (int i = 0; i < 16; i++)
        n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%.17g", i ? ", " : "[", m[i]);
    snprintf(buf + n, sizeof buf - n, "]");
    put(v, name, "%s", buf);
}

/* The camera in world coordinates: the suite's is relative to the scene's
 * origin (camera.h). */
static camera world_camera(const ext_job *j)
{
    camera c = *j->cam;
    for (int k = 0; k < 3; k++)
        c.eye[k] += j->s ? j->s->origin[k] : 0;
    return c;
}

static void fill_values(const ext_job *j, const char *out, const char *camera_json, ext_values *v)
{
    camera c = world_camera(j);
    double view[16], proj[16];
    camera_view_matrix(&c, view);
    camera_proj_matrix(&c, 0, proj);
    v->n = 0;
    put(v, "scene", "%s", j->scene_path);
    put(v, "out", "%s", out);
    put(v, "camera", "%s", camera_json);
    put(v, "width", "%d", c.width);
    put(v, "height", "%d", c.height);
    put(v, "look_from", "%.17g,%.17g,%.17g", c.eye[0], c.eye[1], c.eye[2]);
    put(v, "look_at", "%.17g,%.17g,%.17g", c.eye[0] + c.forward[0], c.eye[1] + c.forward[1],
        c.eye[2] + c.forward[2]);
    put(v, "up", "%.17g,%.17g,%.17g", c.up[0], c.up[1], c.up[2]);
    put(v, "yfov", "%.17g", c.yfov);
    put(v, "yfov_deg", "%.17g", c.yfov * 180 / M_PI);
    put(v, "near", "%.17g", c.znear);
    put(v, "far", "%.17g", c.zfar);
    put_matrix(v, "view_matrix", view);
    put_matrix(v, "proj_matrix", proj);
    put(v, "radius", "%.17g", j->radius);
    put(v, "seed", "%u", j->seed);
    put(v, "point", "%s", j->point);
    put(v, "frame", "%d", j->frame);
    put(v, "time", "%.17g", j->frame_time);
    for (int k = 0; k < j->r->param_count; k++)
        put(v, j->r->params[k], "%.17g", j->params[k]);
}

/* word with every {NAME} replaced; -1 when it does not fit. */
static int substitute(const char *word, const ext_values *v, char *out, size_t size)
{
    size_t n = 0;
    for (const char *c = word; *c;) {
        const char *end = *c == '{' ? strchr(c, '}') : NULL;
        int k = -1;
        for (int i = 0; end && i < v->n && k < 0; i++)
            if (strlen(v->names[i]) == (size_t)(end - c - 1) &&
                strncmp(c + 1, v->names[i], (size_t)(end - c - 1)) == 0)
                k = i;
        const char *add = k >= 0 ? v->values[k] : c;
        size_t len = k >= 0 ? strlen(add) : 1;
        if (n + len >= size)
            return -1;
        memcpy(out + n, add, len);
        n += len;
        c = k >= 0 ? end + 1 : c + 1;
    }
    out[n] = '\0';
    return 0;
}

/* camera.json: every placeholder's value, numbers as numbers. */
static int write_camera_json(const ext_values *v, const char *path, ao_error *err)
{
    cJSON *o = cJSON_CreateObject();
    static const char *const vectors[] = {"look_from", "look_at", "up", "view_matrix",
                                          "proj_matrix"};
    for (int i = 0; i < v->n; i++) {
        const char *s = v->values[i];
        int vector = 0;
        for (size_t k = 0; k < sizeof vectors / sizeof *vectors; k++)
            vector |= strcmp(v->names[i], vectors[k]) == 0;
        if (vector) {
            char buf[1100];
            snprintf(buf, sizeof buf, s[0] == '[' ? "%s" : "[%s]", s);
            cJSON *a = cJSON_ParseWithOpts(buf, NULL, 1);
            int numbers = cJSON_IsArray(a);
            for (const cJSON *e = a ? a->child : NULL; e; e = e->next)
                numbers &= cJSON_IsNumber(e) && isfinite(e->valuedouble);
            cJSON_Delete(a);
            /* As the words have them, digit for digit: cJSON prints a
             * number to 15 digits when it is near enough (1.6000000000000003
             * as 1.6), and a command that checks its camera against its
             * words, or reprojects by it, must get the same double. */
            if (numbers) {
                cJSON_AddRawToObject(o, v->names[i], buf);
                continue;
            }
        }
        /* A path or an id is a string whatever it looks like. */
        int text = strcmp(v->names[i], "point") == 0 || strcmp(v->names[i], "scene") == 0 ||
                   strcmp(v->names[i], "out") == 0 || strcmp(v->names[i], "camera") == 0;
        cJSON *num = text ? NULL : cJSON_ParseWithOpts(s, NULL, 1);
        int number = cJSON_IsNumber(num) && isfinite(num->valuedouble);
        cJSON_Delete(num);
        if (number)
            cJSON_AddRawToObject(o, v->names[i], s); /* digit for digit, as above */
        else
            cJSON_AddStringToObject(o, v->names[i], s);
    }
    int rc = jsonout_write(o, path, err);
    cJSON_Delete(o);
    return rc;
}

/* ---- running it --------------------------------------------------------- */

/* The last non-empty line of a file (a command's stderr), at most size - 1
 * characters of it. */
static void last_line(const char *path, char *out, size_t size)
{
    out[0] = '\0';
    FILE *f = fopen(path, "rb");
    if (!f)
        return;
    char buf[4096];
    if (fseek(f, 0, SEEK_END) == 0) {
        long len = ftell(f);
        fseek(f, len > (long)sizeof buf - 1 ? len - (long)sizeof buf + 1 : 0, SEEK_SET);
    }
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r' || buf[n - 1] == ' '))
        buf[--n] = '\0';
    const char *start = strrchr(buf, '\n');
    start = start ? start + 1 : buf;
    /* Only printable characters reach a message. */
    size_t k = 0;
    for (const char *c = start; *c && k + 1 < size; c++)
        out[k++] = (unsigned char)*c >= 32 && *c != 127 ? *c : '?';
    out[k] = '\0';
}

/* Every process of ours that outlived its command: with this process a
 * child subreaper, whatever a command left running, even in a session of
 * its own (setsid), is our child once the command is gone; each is
 * killed and reaped, and their own children after them. */
static void kill_orphans(void)
{
    for (int round = 0; round < 64; round++) {
        char path[64], buf[4096];
        snprintf(path, sizeof path, "/proc/self/task/%ld/children", (long)getpid());
        FILE *f = fopen(path, "r");
        size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
        if (f)
            fclose(f);
        buf[n] = '\0';
        int killed = 0;
        for (char *save = NULL, *t = strtok_r(buf, " \n", &save); t; t = strtok_r(NULL, " \n", &save)) {
            pid_t pid = (pid_t)atol(t);
            if (pid > 0 && kill(pid, SIGKILL) == 0) {
                while (waitpid(pid, NULL, 0) < 0 && errno == EINTR)
                    ;
                killed++;
            }
        }
        if (!killed)
            return;
    }
}

/* Runs argv with stdout and stderr to files, in its own process group,
 * killed past timeout seconds. Returns the wait status, or -1 (timeout:
 * *timed_out = 1). */
static int run_command(char *const *argv, const char *out_log, const char *err_log, double timeout,
                       int *timed_out, double *wall, double *cpu, ao_error *err)
{
    *cpu = NAN;
    *timed_out = 0;
    fflush(NULL);
    /* What the command leaves behind is reparented to us, not to init
     * (kill_orphans). Only the process that runs commands (a --jobs worker,
     * or the sweep without jobs) is one; its other children are none. */
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    double t0 = progress_now();
    pid_t parent = getpid(), pid = fork();
    if (pid < 0) {
        ao_error_set(err, AO_ERR_INTERNAL, "fork: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        setpgid(0, 0);
        /* The command dies with the sweep that waits for it, SIGKILL too. */
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent)
            _exit(126);
        int in = open("/dev/null", O_RDONLY);
        /* The logs are made anew: a link, hard link or FIFO planted at
         * their names is unlinked, never written through or waited on. */
        ao_error le = {0};
        int o = fs_create_fresh(out_log, &le);
        int e = fs_create_fresh(err_log, &le);
        if (in < 0 || o < 0 || e < 0)
            _exit(126);
        dup2(in, 0), dup2(o, 1), dup2(e, 2);
        execvp(argv[0], argv);
        fprintf(stderr, "cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    setpgid(pid, pid); /* both sides: whichever runs first */
    fs_kill_group_on_signals(pid);
    int status = 0;
    for (;;) {
        struct rusage ru;
        pid_t w = wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) {
            /* Its own CPU time and its waited-for children's (a script's
             * renderer): the clock that waiting for another process does
             * not inflate. */
            *cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                   (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
            break;
        }
        if (w < 0 && errno != EINTR) {
            ao_error_set(err, AO_ERR_INTERNAL, "waitpid: %s", strerror(errno));
            return -1;
        }
        if (progress_now() - t0 > timeout) {
            kill(-pid, SIGKILL);
            while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
                ;
            fs_kill_group_on_signals(0);
            kill_orphans();
            *timed_out = 1;
            *wall = progress_now() - t0;
            return -1;
        }
        struct timespec ts = {0, 5 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    *wall = progress_now() - t0;
    /* Whatever it left running in its group goes with it, and whatever
     * left the group (setsid) too. */
    kill(-pid, SIGKILL);
    fs_kill_group_on_signals(0);
    kill_orphans();
    return status;
}

/* The time the renderer reports: wall, CPU, a header attribute of its
 * image, or a number of {out}.json. NaN when it reports none (an error). */
static double reported_time(const sweep_renderer *r, const image *img, const char *out, double wall,
                            double cpu, ao_error *err)
{
    if (strcmp(r->timing, "wall") == 0)
        return wall;
    if (strcmp(r->timing, "cpu") == 0)
        return cpu;
    const char *key = strchr(r->timing, ':') + 1;
    double t = NAN;
    if (strncmp(r->timing, "header:", 7) == 0) {
        const char *v = image_get_meta(img, META_TIMING_REPORTED);
        char *end = NULL;
        t = v ? strtod(v, &end) : NAN;
        if (!v || end == v)
            t = NAN;
        if (isnan(t))
            ao_error_set(err, AO_ERR_INTERNAL, "timing %s: the image has no number %s in its header",
                         r->timing, key);
    } else {
        char path[1200];
        snprintf(path, sizeof path, "%s.json", out);
        ao_error je = {0};
        cJSON *o = jsonout_read(path, FS_MAX_JSON, &je);
        const cJSON *v = o ? cJSON_GetObjectItemCaseSensitive(o, key) : NULL;
        t = cJSON_IsNumber(v) ? v->valuedouble : NAN;
        if (isnan(t))
            ao_error_set(err, AO_ERR_INTERNAL, "timing %s: %s has no number %s%s%s", r->timing,
                         path, key, je.msg[0] ? ": " : "", je.msg);
        cJSON_Delete(o);
    }
    if (!isnan(t) && !(t >= 0 && t < 1e9)) {
        ao_error_set(err, AO_ERR_INTERNAL, "timing %s: %g is not a time in seconds", r->timing, t);
        t = NAN;
    }
    return t;
}

/* The command's image as the suite's: checked, decoded, on the reference's
 * surface. */
/* A command's depth channel (view depth along the view axis, as the
 * reference's and Cycles' Z): its own mask and depth, a pixel surface where
 * its first hit is there and is the reference's. Where its first surface is
 * not the reference's (a sub-pixel fin one of them hits, an importer's own
 * tessellation, the background), the two masks differ: the pixel is
 * counted (mask_disagree) and not scored, as for the built-in renderer. */
static int own_depth(const ext_job *j, const image *in, image *img, const char *path,
                     ao_error *err)
{
    const float *z = image_channel(in, j->r->depth);
    if (!z) {
        ao_error_set(err, AO_ERR_INPUT, "%s has no channel %s (its \"depth\")", path, j->r->depth);
        return -1;
    }
    size_t n = (size_t)img->width * img->height;
    const float *rm = j->ref ? image_channel(j->ref, "mask") : NULL;
    const float *rd = j->ref ? image_channel(j->ref, "depth") : NULL;
    float *mask = image_add_channel(img, "mask", 0), *depth = image_add_channel(img, "depth", 0);
    if (!mask || !depth) {
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        int surface = isfinite(z[i]) && z[i] > 0 && z[i] < j->cam->zfar;
        int ref_surface = rm && rm[i] > 0.5f;
        int same = !ref_surface || !rd || fabsf(z[i] - rd[i]) <= EXT_DEPTH_AGREE * rd[i];
        mask[i] = surface && same ? 1.0f : 0.0f;
        depth[i] = surface ? z[i] : 0.0f;
    }
    return 0;
}

static image *take_image(const ext_job *j, const char *path, ao_error *err)
{
    const sweep_renderer *r = j->r;
    if (!fs_exists(path)) {
        ao_error_set(err, AO_ERR_INTERNAL, "it exited 0 but wrote no %s", path);
        return NULL;
    }
    image *in = image_read(path, err);
    if (!in)
        return NULL;
    image *img = NULL;
    const float *src = image_channel(in, r->channel);
    if (in->width != j->cam->width || in->height != j->cam->height) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s is %dx%d, not the %dx%d it was asked for", path,
                     in->width, in->height, j->cam->width, j->cam->height);
    } else if (!src) {
        char names[256] = "";
        for (int c = 0; c < in->channel_count; c++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", c ? ", " : "",
                     in->names[c]);
        ao_error_set(err, AO_ERR_INTERNAL, "%s has no channel %s (it has %s)", path, r->channel,
                     names);
    } else if ((img = image_create(in->width, in->height, err))) {
        size_t n = (size_t)in->width * in->height;
        float *ao = image_add_channel(img, "ao", 0);
        const float *mask = j->ref ? image_channel(j->ref, "mask") : NULL;
        long nonfinite = 0, outside = 0;
        for (size_t i = 0; ao && i < n; i++) {
            double v = src[i];
            if (!isfinite(v)) {
                nonfinite++;
                continue;
            }
            if (r->decode_srgb)
                v = image_srgb_to_linear((float)(v < 0 ? 0 : v > 1 ? 1 : v));
            /* Within a float's rounding of [0, 1], it is in it. */
            if ((!mask || mask[i] > 0.5f) && (v < -1e-4 || v > 1 + 1e-4))
                outside++;
            ao[i] = (float)(v < 0 ? 0 : v > 1 ? 1 : v);
        }
        if (nonfinite || outside) {
            ao_error_set(err, AO_ERR_INTERNAL, "%s: %ld values not finite, %ld surface values "
                         "outside [0, 1] in channel %s (AO is a visibility, 1 = unoccluded)",
                         path, nonfinite, outside, r->channel);
            image_destroy(img);
            img = NULL;
        }
        if (img && r->depth[0] && own_depth(j, in, img, path, err) != 0) {
            image_destroy(img);
            img = NULL;
        }
        /* No depth of its own: scored on the reference's mask and depth. */
        static const char *const copy[] = {"mask", "depth"};
        for (int k = 0; img && j->ref && !r->depth[0] && k < 2; k++) {
            const float *c = image_channel(j->ref, copy[k]);
            float *d = c ? image_add_channel(img, copy[k], 0) : NULL;
            if (d)
                memcpy(d, c, n * sizeof *d);
        }
        /* Its header's time (header:KEY), kept under a name of ours: the
         * engine's own attributes are its, not this image's. */
        const char *key = strncmp(r->timing, "header:", 7) == 0 ? r->timing + 7 : NULL;
        const char *v = key ? image_get_meta(in, key) : NULL;
        if (img && v)
            image_set_meta(img, META_TIMING_REPORTED, v);
    }
    image_destroy(in);
    return img;
}

int ext_render(const ext_job *j, image **out_img, ao_error *err)
{
    const sweep_renderer *r = j->r;
    *out_img = NULL;
    char out[1100], cam_json[1200], out_log[1200], err_log[1200], image_path[2048];
    snprintf(out, sizeof out, "%s/%s", j->work, j->point);
    snprintf(cam_json, sizeof cam_json, "%s/camera.json", j->work);
    snprintf(out_log, sizeof out_log, "%s/stdout.txt", j->work);
    snprintf(err_log, sizeof err_log, "%s/stderr.txt", j->work);
    /* The work folder is ours: a link planted at its name (points/ may be
     * shared, a cache's names predictable) is replaced, never entered. */
    struct stat st;
    if (lstat(j->work, &st) == 0 && !S_ISDIR(st.st_mode) && unlink(j->work) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot replace: %s", j->work, strerror(errno));
        return -1;
    }
    if (fs_mkdirs(j->work, err) != 0)
        return -1;
    ext_values *v = calloc(1, sizeof *v);
    char(*words)[2048] = calloc(SWEEP_MAX_ARGS, sizeof *words);
    char *argv[SWEEP_MAX_ARGS + 1] = {0};
    int rc = v && words ? 0 : -1;
    if (rc)
        ao_error_set(err, AO_ERR_INTERNAL, "out of memory");
    if (rc == 0) {
        fill_values(j, out, cam_json, v);
        rc = write_camera_json(v, cam_json, err);
    }
    for (int k = 0; rc == 0 && k < r->argc; k++) {
        if (substitute(r->argv[k], v, words[k], sizeof words[k]) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: command[%d]: too long with its values", r->name, k);
            rc = -1;
        }
        argv[k] = words[k];
    }
    if (rc == 0 && substitute(r->output, v, image_path, sizeof image_path) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: output: too long with its values", r->name);
        rc = -1;
    }
    if (rc == 0)
        remove(image_path); /* never a stale image of an earlier run */
    int timed_out = 0, status = 0;
    double wall = 0, cpu = NAN;
    if (rc == 0)
        status = run_command(argv, out_log, err_log, r->timeout, &timed_out, &wall, &cpu, err);
    char last[300] = "";
    if (rc == 0 && (status < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
        last_line(err_log, last, sizeof last);
        if (timed_out)
            ao_error_set(err, AO_ERR_INTERNAL, "%s timed out after %.0f s (its timeout; "
                         "\"timeout\": seconds allows more)%s%s", r->name, r->timeout,
                         last[0] ? "; its last line: " : "", last);
        else if (status >= 0)
            ao_error_set(err, AO_ERR_INTERNAL, "%s failed (%s %d)%s%s", r->name,
                         WIFEXITED(status) ? "exit" : "signal",
                         WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status),
                         last[0] ? ": " : "", last);
        rc = -1;
    }
    image *img = NULL;
    if (rc == 0 && !(img = take_image(j, image_path, err))) {
        ao_error_prefix(err, "%s: ", r->name);
        rc = -1;
    }
    if (rc == 0) {
        double t = reported_time(r, img, out, wall, cpu, err);
        if (isnan(t)) {
            ao_error_prefix(err, "%s: ", r->name);
            rc = -1;
        } else {
            ssao_frame_time one = {.seconds = t, .wall = wall, .cpu = cpu};
            if (j->time)
                *j->time = one;
            ext_record_times(r, &one, 1, "one run", img);
        }
    }
    if (rc == 0) {
        char cmdline[4096];
        size_t n = 0;
        for (int k = 0; k < r->argc && n < sizeof cmdline; k++)
            n += (size_t)snprintf(cmdline + n, sizeof cmdline - n, "%s%s", k ? " " : "", argv[k]);
        image_set_meta(img, META_RENDERER, r->name);
        image_set_meta(img, META_RENDERER_HASH, r->source_hash);
        image_set_meta(img, META_COMMAND, cmdline);
        image_set_meta(img, META_GL_RENDERER, "");
        *out_img = img;
        /* Its files are of no use once its image is ours; a failure's are
         * kept for whoever looks into it. */
        remove(image_path), remove(cam_json), remove(out_log), remove(err_log);
        snprintf(image_path, sizeof image_path, "%s.json", out);
        remove(image_path);
        rmdir(j->work);
    } else {
        image_destroy(img);
        size_t n = strlen(err->msg);
        snprintf(err->msg + n, sizeof err->msg - n, " (its files: %s)", j->work);
    }
    free(v);
    free(words);
    return rc;
}

void ext_record_times(const sweep_renderer *r, const ssao_frame_time *runs, int n, const char *order,
                      image *img)
{
    char method[160];
    snprintf(method, sizeof method, "%s (%s, the command's report)", r->timing,
             strcmp(r->timing, "wall") == 0  ? "the wall clock around the whole command"
             : strcmp(r->timing, "cpu") == 0 ? "the command's CPU time, its children's too"
                                             : "its own number");
    ssao_clock clk = {.clock = r->timing, .method = method};
    ssao_timing_write(img, runs, n, &clk, order);
}
