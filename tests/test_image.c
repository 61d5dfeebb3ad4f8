/* Image I/O: EXR round trips bit-exact with names and metadata, PNG 8-bit
 * encoding, atomic writes that leave nothing behind on failure. */
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "fsutil.h"
#include "image.h"
#include "rng.h"

static int count_files(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += e->d_name[0] != '.' || strstr(e->d_name, ".tmp.") != NULL;
    if (d)
        closedir(d);
    return n;
}

/* Ctrl-C in the middle of a write: a child opens an atomic stream, writes,
 * and interrupts itself before the commit. It must die of SIGINT, leave no
 * temporary file, and leave an earlier file of that name as it was. */
static void test_interrupted_write(void)
{
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/interrupt", check_tmpdir());
    mkdir(dir, 0755);
    snprintf(path, sizeof path, "%s/out.txt", dir);
    CHECK(fs_write_atomic(path, "old\n", 4, NULL) == 0, "first write");
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        fs_remove_temps_on_signals();
        char tmp[700];
        FILE *f = fs_open_temp(path, tmp, sizeof tmp, NULL);
        if (!f)
            _exit(3);
        fputs("half of a new file", f);
        fflush(f);
        raise(SIGINT);
        _exit(4); /* not reached */
    }
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT, "the child died of SIGINT (status %d)",
          status);
    CHECK(count_files(dir) == 1, "no temporary file left (%d entries)", count_files(dir));
    size_t n = 0;
    char *text = fs_read_all(path, FS_MAX_JSON, &n, NULL);
    CHECK(text && n == 4 && memcmp(text, "old\n", 4) == 0, "the earlier file is intact");
    free(text);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_interrupted_write();
    char path[512], png[512];
    snprintf(path, sizeof path, "%s/img.exr", check_tmpdir());
    snprintf(png, sizeof png, "%s/img.png", check_tmpdir());

    /* Odd size (not a multiple of ZIP's 16-line chunks), arbitrary bits. */
    image *img = image_create(37, 23, NULL);
    const char *names[] = {"ao", "stderr", "mask", "N.x", "ao_r0.25", "depth"};
    rng_pcg32 r = rng_pcg32_seed(7, 1);
    for (int c = 0; c < 6; c++) {
        float *ch = image_add_channel(img, names[c], 0.0f);
        for (int i = 0; i < 37 * 23; i++) {
            uint32_t bits;
            do
                bits = rng_pcg32_next(&r);
            while (((bits >> 23) & 0xff) == 0xff); /* finite floats, denormals included */
            memcpy(&ch[i], &bits, 4);
        }
    }
    image_set_meta(img, "ssaoval.kernel", "20");
    image_set_meta(img, "ssaoval.camera", "eye=1,2,3 yfov_deg=60");
    ao_error err = {0};
    CHECK(image_write_exr(img, path, &err) == 0, "write: %s", err.msg);
    image *back = image_read(path, &err);
    CHECK(back != NULL, "read: %s", err.msg);
    if (back) {
        CHECK(back->width == 37 && back->height == 23, "size");
        CHECK(back->channel_count == 6, "channels %d", back->channel_count);
        for (int c = 0; c < 6; c++) {
            float *a = image_channel(img, names[c]), *b = image_channel(back, names[c]);
            CHECK(b && memcmp(a, b, 37 * 23 * sizeof(float)) == 0, "channel %s bit-exact", names[c]);
        }
        const char *k = image_get_meta(back, "ssaoval.kernel");
        CHECK(k && strcmp(k, "20") == 0, "metadata kernel");
        const char *cam = image_get_meta(back, "ssaoval.camera");
        CHECK(cam && strcmp(cam, "eye=1,2,3 yfov_deg=60") == 0, "metadata camera");
    }
    image_destroy(back);

    /* PNG: value v is stored as round(255 v), clamped, no transfer curve. */
    image *grey = image_create(256, 2, NULL);
    float *g = image_add_channel(grey, "ao", 0.0f);
    for (int i = 0; i < 256; i++) {
        g[i] = i / 255.0f;
        g[256 + i] = (float)i / 128.0f - 0.5f; /* out-of-range values clamp */
    }
    const char *ao[1] = {"ao"};
    CHECK(image_write_png(grey, ao, 1, png, &err) == 0, "png: %s", err.msg);
    image *pb = image_read(png, &err);
    CHECK(pb && image_channel(pb, "R") && image_channel(pb, "Y"), "png channels R and Y");
    if (pb && image_channel(pb, "Y")) {
        const float *y = image_channel(pb, "Y");
        int bad = 0;
        for (int i = 0; i < 256; i++) {
            bad += fabsf(y[i] - i / 255.0f) > 1e-6f;
            float want = fminf(1.0f, fmaxf(0.0f, g[256 + i]));
            bad += fabsf(y[256 + i] - roundf(want * 255) / 255) > 1e-6f;
        }
        CHECK(bad == 0, "%d PNG values off", bad);
    }
    image_destroy(pb);

    /* Atomic: a failed write leaves no file and no temporary behind, and
     * keeps the file that was there. */
    int before = count_files(check_tmpdir());
    char nodir[600];
    snprintf(nodir, sizeof nodir, "%s/no/such/folder/x.exr", check_tmpdir());
    ao_error e2 = {0};
    CHECK(image_write_exr(img, nodir, &e2) != 0 && e2.code == AO_ERR_INPUT, "write to a missing folder fails");
    CHECK(strstr(e2.msg, "x.exr") != NULL, "error names the file: %s", e2.msg);
    CHECK(count_files(check_tmpdir()) == before, "no files left behind");
    image *mis = image_read(nodir, &e2);
    CHECK(mis == NULL, "reading a missing file fails");
    /* Reading a corrupt EXR: an error, not a crash. */
    size_t n;
    char *bytes = fs_read_all(path, FS_MAX_JSON, &n, NULL);
    char cut[600];
    snprintf(cut, sizeof cut, "%s/cut.exr", check_tmpdir());
    fs_write_atomic(cut, bytes, n / 2, NULL);
    ao_error e3 = {0};
    image *c = image_read(cut, &e3);
    CHECK(c == NULL && e3.code == AO_ERR_INPUT, "truncated EXR is an input error");
    image_destroy(c);
    free(bytes);
    image_destroy(grey);
    image_destroy(img);
    return check_finish();
}
