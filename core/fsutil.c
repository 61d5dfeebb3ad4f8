#define _POSIX_C_SOURCE 200809L
#include "fsutil.h"

#include <errno.h>
#include <limits.h>
#include <fcntl.h>
#include <stdint.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <linux/magic.h>
#include <unistd.h>

/* The last temporary names handed out, for the signal handler: on SIGINT,
 * SIGTERM or SIGHUP it unlinks them all and dies of the signal. A name
 * whose file was renamed into place already no longer exists, so the
 * finished outputs are untouched; only writes in flight go. */
#define TEMP_RING 16
static char temp_ring[TEMP_RING][1024];

/* The next temporary name beside path; 0, or -1 when it does not fit. */
static int temp_name(const char *path, char *tmp, size_t tmp_size)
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

int fs_create_temp(const char *path, char *tmp, size_t tmp_size, ao_error *err)
{
    /* A name that exists already (planted, or left by a killed run) is
     * passed over; after this many there is something wrong with the folder. */
    for (int tries = 0; tries < 64; tries++) {
        if (temp_name(path, tmp, tmp_size) != 0) {
            ao_error_set(err, AO_ERR_INPUT, "%s: path too long", path);
            return -1;
        }
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd >= 0)
            return fd;
        if (errno != EEXIST) {
            ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: %s", path, strerror(errno));
            return -1;
        }
    }
    ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: 64 temporary names beside it exist",
                 path);
    return -1;
}

/* A command the runner waits for (runner/external.c), in a process group
 * of its own: an interrupted sweep takes it along instead of leaving it
 * rendering. */
static volatile sig_atomic_t child_group;

void fs_kill_group_on_signals(long pgid)
{
    child_group = (sig_atomic_t)pgid;
}

static void remove_temps_and_die(int sig)
{
    if (child_group > 0)
        kill(-(pid_t)child_group, SIGKILL);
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

static _Thread_local struct {
    int on, count, overflow;
    char tmp[FS_STAGE_MAX][1024], path[FS_STAGE_MAX][1024];
} stage;

void fs_stage_begin(void)
{
    stage.on = 1, stage.count = 0, stage.overflow = 0;
}

int fs_stage_end(int commit, ao_error *err)
{
    int rc = 0;
    stage.on = 0;
    if (commit && stage.overflow) {
        ao_error_set(err, AO_ERR_INTERNAL, "more than %d outputs staged at once", FS_STAGE_MAX);
        commit = 0, rc = -1;
    }
    for (int i = 0; i < stage.count; i++) {
        if (commit && rc == 0) {
            rc = fs_commit(stage.tmp[i], stage.path[i], err);
            continue;
        }
        unlink(stage.tmp[i]);
    }
    stage.count = 0;
    return rc;
}

int fs_commit(const char *tmp, const char *path, ao_error *err)
{
    if (stage.on) {
        if (stage.count == FS_STAGE_MAX || strlen(tmp) >= sizeof stage.tmp[0] ||
            strlen(path) >= sizeof stage.path[0]) {
            stage.overflow = 1;
            unlink(tmp);
            ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot stage another output", path);
            return -1;
        }
        snprintf(stage.tmp[stage.count], sizeof stage.tmp[0], "%s", tmp);
        snprintf(stage.path[stage.count++], sizeof stage.path[0], "%s", path);
        return 0;
    }
    if (rename(tmp, path) != 0) {
        int en = errno; /* remove() may change errno */
        remove(tmp);
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: %s", path, strerror(en));
        return -1;
    }
    return 0;
}

int fs_write_atomic(const char *path, const void *data, size_t size, ao_error *err)
{
    if (fs_check_writable(path, err) != 0)
        return -1;
    char tmp[4096];
    int fd = fs_create_temp(path, tmp, sizeof tmp, err);
    if (fd < 0)
        return -1;
    const char *p = data;
    size_t left = size;
    int en = 0;
    while (left > 0) {
        ssize_t w = write(fd, p, left);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            en = w < 0 ? errno : ENOSPC;
            break;
        }
        p += w, left -= (size_t)w;
    }
    if (close(fd) != 0 && !en)
        en = errno;
    if (en) {
        unlink(tmp);
        ao_error_set(err, AO_ERR_INTERNAL, "%s: write failed: %s", path, strerror(en));
        return -1;
    }
    return fs_commit(tmp, path, err);
}

int fs_open_regular(const char *path, size_t max, size_t *size, ao_error *err)
{
    /* O_NONBLOCK: opening a FIFO for reading would wait for a writer. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not a regular file (%s)", path,
                     S_ISDIR(st.st_mode)    ? "a folder"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "a device");
        close(fd);
        return -1;
    }
    /* /proc and /sys hold "regular" files of size 0 that read on for ever
     * (/proc/self/pagemap) or change as read: nothing a user hands over. */
    struct statfs sf;
    if (fstatfs(fd, &sf) == 0 && (sf.f_type == PROC_SUPER_MAGIC || sf.f_type == SYSFS_MAGIC ||
                                  sf.f_type == DEBUGFS_MAGIC || sf.f_type == TRACEFS_MAGIC)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not a regular file (a /proc or /sys entry, whose size "
                     "says nothing of what it reads)", path);
        close(fd);
        return -1;
    }
    if ((uintmax_t)st.st_size > max) {
        ao_error_set(err, AO_ERR_INPUT, "%s: %jd bytes, over the limit of %zu MiB for this file",
                     path, (intmax_t)st.st_size, max >> 20);
        close(fd);
        return -1;
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0)
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    if (size)
        *size = (size_t)st.st_size;
    return fd;
}

int fs_check_regular(const char *path, size_t max, ao_error *err)
{
    int fd = fs_open_regular(path, max, NULL, err);
    if (fd < 0)
        return -1;
    close(fd);
    return 0;
}

char *fs_read_all(const char *path, size_t max, size_t *size, ao_error *err)
{
    size_t expect = 0;
    int fd = fs_open_regular(path, max, &expect, err);
    if (fd < 0)
        return NULL;
    /* The file may change while it is read: never past max, whatever it
     * said its size was. */
    size_t cap = expect + 1, len = 0;
    char *buf = malloc(cap + 1);
    for (;;) {
        if (!buf) {
            close(fd);
            ao_error_set(err, AO_ERR_INTERNAL, "%s: out of memory", path);
            return NULL;
        }
        ssize_t got = read(fd, buf + len, cap - len);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            int en = errno;
            free(buf);
            close(fd);
            ao_error_set(err, AO_ERR_INPUT, "%s: read error: %s", path, strerror(en));
            return NULL;
        }
        if (got == 0)
            break;
        len += (size_t)got;
        if (len > max) {
            free(buf);
            close(fd);
            ao_error_set(err, AO_ERR_INPUT, "%s: grew over the limit of %zu MiB while read",
                         path, max >> 20);
            return NULL;
        }
        if (len == cap) {
            cap *= 2;
            char *grown = realloc(buf, cap + 1);
            if (!grown)
                free(buf);
            buf = grown;
        }
    }
    close(fd);
    buf[len] = '\0';
    if (size)
        *size = len;
    return buf;
}

int fs_relative(const char *from_dir, const char *path, char *out, size_t size)
{
    char a[PATH_MAX], b[PATH_MAX];
    snprintf(out, size, "%s", path);
    if (!realpath(from_dir, a) || !realpath(path, b))
        return -1;
    /* The common leading components, then one ".." per component of a
     * left over and the rest of b. */
    size_t common = 0, i = 0;
    for (;; i++) {
        int end_a = a[i] == '\0' || a[i] == '/', end_b = b[i] == '\0' || b[i] == '/';
        if (end_a && end_b)
            common = i;
        if (a[i] != b[i] || a[i] == '\0')
            break;
    }
    if (a[i] == '\0' && b[i] == '/')
        common = i;
    size_t n = 0;
    for (const char *c = a + common; *c; c++)
        if (*c == '/' && n + 4 < size)
            memcpy(out + n, "../", 3), n += 3;
    const char *rest = b + common + (b[common] == '/');
    int len = snprintf(out + n, size - n, "%s", rest);
    if (len < 0 || (size_t)len >= size - n) {
        snprintf(out, size, "%s", path);
        return -1;
    }
    return 0;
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
    int fd = fs_create_temp(path, tmp, tmp_size, err);
    if (fd < 0)
        return NULL;
    FILE *f = fdopen(fd, "w");
    if (!f) {
        ao_error_set(err, AO_ERR_INTERNAL, "%s: cannot write: %s", path, strerror(errno));
        close(fd);
        unlink(tmp);
    }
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
    char *data = fs_read_all(from, FS_MAX_SCENE_FILE, &size, err);
    if (!data)
        return -1;
    int rc = fs_write_atomic(to, data, size, err);
    free(data);
    return rc;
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
    /* A FIFO, socket or device where an output goes is someone's: the
     * rename would replace it with a file. (A symbolic link is replaced
     * itself, its target untouched.) */
    if (lstat(path, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode)) {
        ao_error_set(err, AO_ERR_INPUT, "%s: not a regular file (%s): not replaced", path,
                     S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket" : "a device");
        return -1;
    }
    return 0;
}

unsigned long long fs_physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? (unsigned long long)pages * (unsigned long long)page : 0;
}

int fs_mkdirs_real(const char *root, const char *path, ao_error *err)
{
    size_t n = strlen(root);
    if (strncmp(path, root, n) != 0 || (path[n] && path[n] != '/'))
        return fs_mkdirs(path, err); /* not under root: the user's own folders */
    if (fs_mkdirs(root, err) != 0)
        return -1;
    /* Each folder below root made or checked in turn, before the next is
     * made in it: a link planted at any of them is refused before anything
     * is made through it. */
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    size_t len = strlen(buf);
    for (size_t i = n + 1; i <= len; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        char c = buf[i];
        buf[i] = '\0';
        struct stat st = {0};
        int made = lstat(buf, &st) != 0 && errno == ENOENT && mkdir(buf, 0777) == 0;
        if (lstat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
            int missing = !made && errno == ENOENT;
            ao_error_set(err, AO_ERR_INPUT, "%s: %s where ssaoval keeps a folder of its own%s",
                         buf, missing ? "cannot be made" : S_ISLNK(st.st_mode) ? "a symbolic link"
                                                                               : "not a folder",
                         missing ? "" : ": remove it");
            return -1;
        }
        buf[i] = c;
    }
    return 0;
}

int fs_create_fresh(const char *path, ao_error *err)
{
    /* Whatever is there (a planted link, hard link or FIFO) loses its name
     * alone; its target is never opened. */
    if (unlink(path) != 0 && errno != ENOENT) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot replace: %s", path, strerror(errno));
        return -1;
    }
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot create: %s", path, strerror(errno));
    return fd;
}

int fs_is_regular_inside(const char *path, const char *dir)
{
    struct stat st;
    char rp[PATH_MAX], rd[PATH_MAX];
    if (lstat(path, &st) != 0 || !S_ISREG(st.st_mode) || !realpath(path, rp) || !realpath(dir, rd))
        return 0;
    size_t n = strlen(rd);
    return strncmp(rp, rd, n) == 0 && (rp[n] == '/' || (n == 1 && rd[0] == '/'));
}

int fs_lock_folder(const char *dir, const char *what, ao_error *err)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.ssaoval.lock", dir);
    /* O_NOFOLLOW: never a planted link's target. A hard link to another
     * file is left as it is: the pid is written only into a lock file of
     * one link, ours. */
    int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0666);
    struct stat st;
    if (fd >= 0 && (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1)) {
        close(fd);
        ao_error_set(err, AO_ERR_INPUT, "%s: not a lock file of ssaoval's (%s): remove it", path,
                     S_ISREG(st.st_mode) ? "a hard link to another file" : "not a regular file");
        return -1;
    }
    if (fd < 0) {
        ao_error_set(err, AO_ERR_INPUT, "%s: cannot lock: %s", path, strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        char pid[32] = "";
        ssize_t n = pread(fd, pid, sizeof pid - 1, 0);
        pid[n > 0 ? n : 0] = '\0';
        pid[strcspn(pid, "\n")] = '\0';
        close(fd);
        ao_error_set(err, AO_ERR_INPUT, "%s: another ssaoval (pid %s) is writing this folder: "
                     "wait for it, or use another -o", dir, pid[0] ? pid : "unknown");
        return -1;
    }
    char pid[64];
    int n = snprintf(pid, sizeof pid, "%ld %s\n", (long)getpid(), what);
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)n, 0) != n) {
        /* The lock holds without the pid: only the message would lack it. */
    }
    return fd;
}

int fs_check_ending(const char *path, const char *ext, const char *what, ao_error *err)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n > e && strcasecmp(path + n - e, ext) == 0)
        return 0;
    ao_error_set(err, AO_ERR_INPUT, "%s: %s files must end in %s", path, what, ext);
    return -1;
}
