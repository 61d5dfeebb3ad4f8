#define _POSIX_C_SOURCE 200809L
#include "fsutil.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

/* The last temporary names handed out, for the signal handler: on SIGINT,
 * SIGTERM or SIGHUP it unlinks them all and dies of the signal. A name
 * whose file was renamed into place already no longer exists, so the
 * finished outputs are untouched; only writes in flight go. */
#define TEMP_RING 16
static char temp_ring[TEMP_RING][1024];

int fs_temp_path(const char *path, char *tmp, size_t tmp_size)
{
    static atomic_uint counter;
    unsigned n = atomic_fetch_add(&counter, 1);
    const char *slash = strrchr(path, '/');
    int dir_len = slash ? (int)(slash - path + 1) : 0;
    const char *base = slash ? slash + 1 : path;
    int len = snprintf(tmp, tmp_size, "%.*s.%s.tmp.%ld.%u", dir_len, path, base,
                       (long)getpid(), n);
    if (len < 0 || (size_t)len >= tmp_size)
        return -1;
    if ((size_t)len < sizeof temp_ring[0])
        memcpy(temp_ring[n % TEMP_RING], tmp, (size_t)len + 1);
    return 0;
}

static void remove_temps_and_die(int sig)
{
    for (int i = 0; i < TEMP_RING; i++)
        if (temp_ring[i][0])
            unlink(temp_ring[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

void fs_remove_temps_on_signals(void)
{
    const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++) {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = remove_temps_and_die;
        sigemptyset(&sa.sa_mask);
        sigaction(sigs[i], &sa, NULL);
    }
}

int fs_commit(const char *tmp, const char *path, ao_error *err)
{
    if (rename(tmp, path) != 0) {
        int en = errno; /* remove() may change errno */
        remove(tmp);
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot write: %s", path, strerror(en));
        return -1;
    }
    return 0;
}

int fs_write_atomic(const char *path, const void *data, size_t size, ao_error *err)
{
    if (fs_check_writable(path, err) != 0)
        return -1;
    char tmp[4096];
    if (fs_temp_path(path, tmp, sizeof tmp) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: path too long", path);
        return -1;
    }
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    size_t wrote = fwrite(data, 1, size, f);
    int bad = (wrote != size) | (fflush(f) != 0);
    bad |= fclose(f) != 0;
    if (bad) {
        remove(tmp);
        ao_error_set(err, AO_ERR_INPUT, "%s: write failed (disk full?)", path);
        return -1;
    }
    return fs_commit(tmp, path, err);
}

char *fs_read_all(const char *path, size_t *size, ao_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    for (;;) {
        if (!buf) {
            fclose(f);
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
            return NULL;
        }
        len += fread(buf + len, 1, cap - len - 1, f);
        if (len < cap - 1)
            break;
        cap *= 2;
        char *grown = realloc(buf, cap);
        if (!grown)
            free(buf);
        buf = grown;
    }
    int failed = ferror(f);
    fclose(f);
    if (failed) {
        free(buf);
        ao_error_set(err, AO_ERR_INPUT, "%s: read error", path);
        return NULL;
    }
    buf[len] = '\0';
    if (size)
        *size = len;
    return buf;
}

int fs_mkdirs(const char *path, ao_error *err)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) {
        ao_error_set(err, AO_ERR_INPUT, "%s: bad folder name", path);
        return -1;
    }
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        char c = buf[i];
        buf[i] = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
            ao_error_set(err, AO_ERR_INPUT, "%s: cannot create folder: %s", buf, strerror(errno));
            return -1;
        }
        buf[i] = c;
    }
    return 0;
}

int fs_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

FILE *fs_open_temp(const char *path, char *tmp, size_t tmp_size, ao_error *err)
{
    if (fs_check_writable(path, err) != 0)
        return NULL;
    FILE *f = fs_temp_path(path, tmp, tmp_size) == 0 ? fopen(tmp, "w") : NULL;
    if (!f)
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: %s", path, strerror(errno));
    return f;
}

int fs_close_commit(FILE *f, const char *tmp, const char *path, ao_error *err)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        unlink(tmp);
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    return fs_commit(tmp, path, err);
}

int fs_copy(const char *from, const char *to, ao_error *err)
{
    size_t size = 0;
    char *data = fs_read_all(from, &size, err);
    if (!data)
        return -1;
    int rc = fs_write_atomic(to, data, size, err);
    free(data);
    return rc;
}

void fs_puts_escaped(FILE *f, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
}

int fs_check_writable(const char *path, ao_error *err)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!path[0] || (slash && slash[1] == '\0')) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not a file name", path);
        return -1;
    }
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot write: no folder %s", path, dir);
        return -1;
    }
    if (access(dir, W_OK) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot write: folder %s: %s", path, dir,
                     strerror(errno));
        return -1;
    }
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: is a folder, not a file", path);
        return -1;
    }
    return 0;
}

int fs_check_ending(const char *path, const char *ext, const char *what, ao_error *err)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n > e && strcasecmp(path + n - e, ext) == 0)
        return 0;
    ao_error_set(err, AO_ERR_INPUT, "%s: %s files must end in %s", path, what, ext);
    return -1;
}
