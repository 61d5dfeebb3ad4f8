#define _POSIX_C_SOURCE 200809L
#include "progress.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

struct progress {
    char label[32];
    uint64_t total, done, rays;
    double start, last_draw;
    int active;
    pthread_mutex_t lock;
};

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

progress *progress_begin(const char *label, uint64_t total)
{
    progress *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    const char *env = getenv("SSAOVAL_PROGRESS");
    p->active = isatty(2) && !(env && strcmp(env, "0") == 0);
    snprintf(p->label, sizeof p->label, "%s", label);
    p->total = total ? total : 1;
    p->start = progress_now();
    pthread_mutex_init(&p->lock, NULL);
    return p;
}

static void draw(progress *p, double now)
{
    double elapsed = now - p->start;
    double frac = (double)p->done / (double)p->total;
    double left = frac > 0 ? elapsed * (1 - frac) / frac : 0;
    int bar = (int)(frac * 30);
    char rays[48] = "";
    if (p->rays)
        snprintf(rays, sizeof rays, " %.1f Mrays/s", (double)p->rays / 1e6 / (elapsed + 1e-9));
    fprintf(stderr, "\r%-10s [%.*s%*s] %llu/%llu%s %.0fs left  ", p->label, bar,
            "##############################", 30 - bar, "", (unsigned long long)p->done,
            (unsigned long long)p->total, rays, left);
    p->last_draw = now;
}

void progress_add(progress *p, uint64_t done, uint64_t rays)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->done += done;
    p->rays += rays;
    if (p->active) {
        double now = progress_now();
        if (now - p->last_draw > 0.1 || p->done == p->total)
            draw(p, now);
    }
    pthread_mutex_unlock(&p->lock);
}

void progress_end(progress *p)
{
    if (!p)
        return;
    if (p->active) {
        draw(p, progress_now());
        fputc('\n', stderr);
    }
    pthread_mutex_destroy(&p->lock);
    free(p);
}
