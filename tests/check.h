/* check: the tests' tiny harness. Each test program counts its checks and
 * ends with the line "N passed, N failed" (read by CI), exit 1 on failure. */
#ifndef CHECK_H
#define CHECK_H

#include <stdio.h>
#include <stdlib.h>

static int check_passed, check_failed, check_skipped;

/* A check that needs what scripts/setup.sh installs (Mesa's EGL, say): where
 * setup ran, its absence is a failure; SSAOVAL_ALLOW_SKIP=1 counts it
 * skipped, and the count is printed. */
#define CHECK_SKIP(...)                                                                      \
    do {                                                                                     \
        const char *allow_ = getenv("SSAOVAL_ALLOW_SKIP");                                   \
        if (allow_ && allow_[0] == '1' && !allow_[1]) {                                      \
            check_skipped++;                                                                 \
            printf("SKIP %s:%d: ", __FILE__, __LINE__);                                      \
        } else {                                                                             \
            check_failed++;                                                                  \
            printf("FAIL %s:%d: (scripts/setup.sh installs it; SSAOVAL_ALLOW_SKIP=1 skips) ", \
                   __FILE__, __LINE__);                                                      \
        }                                                                                    \
        printf(__VA_ARGS__);                                                                 \
        printf("\n");                                                                        \
    } while (0)

#define CHECK(cond, ...)                                                                     \
    do {                                                                                     \
        if (cond) {                                                                          \
            check_passed++;                                                                  \
        } else {                                                                             \
            check_failed++;                                                                  \
            printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);                           \
            printf(__VA_ARGS__);                                                             \
            printf("\n");                                                                    \
        }                                                                                    \
    } while (0)

static inline int check_finish(void)
{
    printf("%d passed, %d failed, %d skipped\n", check_passed, check_failed, check_skipped);
    fflush(stdout);
    return check_failed ? 1 : 0;
}

/* A fresh temporary folder for the files a test writes. */
static inline const char *check_tmpdir(void)
{
    static char dir[64];
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/ssaoval-test-XXXXXX");
        if (!mkdtemp(dir)) {
            perror("mkdtemp");
            exit(1);
        }
    }
    return dir;
}

#endif
