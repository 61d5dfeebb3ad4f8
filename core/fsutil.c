#define _POSIX_C_SOURCE 200809L
#include "fsutil.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int fs_temp_path(const char *path, char *tmp, size_t tmp_size)
{
    static atomic_uint counter;
    unsigned n = atomic_fetch_add(&counter, 1);
    const char *slash = strrchr(path, '/');
    int dir_len = slash ? (int)(slash - path + 1) : 0;
    const char *base = slash ? slash + 1 : path;
    int len = snprintf(tmp, tmp_size, "%.*s.%s.tmp.%ld.%u", dir_len, path, base,
                       (long)getpid(), n);
    return (len < 0 || (size_t)len >= tmp_size) ? -1 : 0;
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
