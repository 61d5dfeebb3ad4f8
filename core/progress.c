#define _POSIX_C_SOURCE 200809L
#include "progress.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* A log hears from a long task at least this often (and at every 5%). */
#define PROGRESS_LOG_SECONDS 10.0

struct progress {
    char label[64];
    uint64_t total, done, rays;
    double start, last_draw;
    double aside, aside_more; /* progress_aside: seconds spent and still expected */
    int active;          /* a bar on a terminal */
    int log;             /* lines for a log: every PROGRESS_LOG_SECONDS or 5% (1: once
                          * the task has run PROGRESS_LOG_SECONDS; 2: from its start) */
    int logged_step;     /* the last 5% step a line was written for */
    int lines;           /* lines written: the last line only after one */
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
    int on = !(env && strcmp(env, "0") == 0), forced = env && strcmp(env, "log") == 0;
    p->active = on && !forced && isatty(2);
    p->log = forced ? 2 : on && !p->active;
    snprintf(p->label, sizeof p->label, "%s", label);
    p->total = total ? total : 1;
    p->start = progress_now();
    p->last_draw = p->start;
    pthread_mutex_init(&p->lock, NULL);
    return p;
}

/* The time left: the counted units' measured rate (the time aside kept
 * out of it) over what is left of them, and the work aside still expected. */
static double time_left(const progress *p, double now)
{
    double frac = (double)p->done / (double)p->total;
    double counted = now - p->start - p->aside;
    return (frac > 0 ? (counted > 0 ? counted : 0) * (1 - frac) / frac : 0) + p->aside_more;
}

static void draw(progress *p, double now)
{
    double elapsed = now - p->start;
    double frac = (double)p->done / (double)p->total;
    double left = time_left(p, now);
    int bar = (int)(frac * 30);
    char rays[48] = "";
    if (p->rays)
        snprintf(rays, sizeof rays, " %.1f Mrays/s", (double)p->rays / 1e6 / (elapsed + 1e-9));
    fprintf(stderr, "\r%-10s [%.*s%*s] %llu/%llu%s %.0fs left  ", p->label, bar,
            "##############################", 30 - bar, "", (unsigned long long)p->done,
            (unsigned long long)p->total, rays, left);
    p->last_draw = now;
}

/* A log's line: a whole line each time, for a CI log or a file. */
static void log_line(progress *p, double now, int final)
{
    double elapsed = now - p->start;
    double frac = (double)p->done / (double)p->total;
    if (final)
        fprintf(stderr, "%s: %llu/%llu done in %.0f s\n", p->label, (unsigned long long)p->done,
                (unsigned long long)p->total, elapsed);
    else
        fprintf(stderr, "%s: %llu/%llu (%.0f%%), %.0f s, about %.0f s left\n", p->label,
                (unsigned long long)p->done, (unsigned long long)p->total, 100 * frac, elapsed,
                time_left(p, now));
    fflush(stderr);
    p->last_draw = now;
    p->logged_step = (int)(frac * 20);
    p->lines++;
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
    } else if (p->log && p->done < p->total) {
        /* A task shorter than PROGRESS_LOG_SECONDS says nothing (a log of
         * many small ones stays readable); a longer one, every 5% and at
         * least every PROGRESS_LOG_SECONDS. */
        double now = progress_now();
        int started = p->log == 2 || p->lines || now - p->start >= PROGRESS_LOG_SECONDS;
        if (started && (now - p->last_draw >= PROGRESS_LOG_SECONDS ||
                        (int)((double)p->done / (double)p->total * 20) > p->logged_step))
            log_line(p, now, 0);
    }
    pthread_mutex_unlock(&p->lock);
}

void progress_aside(progress *p, double seconds, double more)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->aside += seconds;
    p->aside_more = more > 0 ? more : 0;
    pthread_mutex_unlock(&p->lock);
}

void progress_end(progress *p)
{
    if (!p)
        return;
    if (p->active) {
        draw(p, progress_now());
        fputc('\n', stderr);
    } else if (p->log && p->lines) {
        log_line(p, progress_now(), 1);
    }
    pthread_mutex_destroy(&p->lock);
    free(p);
}
