/* The escapes every user string goes through on its way into HTML, a URL,
 * a gnuplot script, a shell command and a CSV file (core/escape.h), on
 * arbitrary bytes: each output must be inert in its context (no markup, no
 * unquoted quote, no control character that ends a command) and must read
 * back as the input. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "escape.h"
#include "fuzz_util.h"

#define CHECK(c) \
    do {         \
        if (!(c)) \
            __builtin_trap(); \
    } while (0)

/* What f wrote, NUL-terminated; the caller frees. */
static char *written(void (*put)(FILE *, const char *), const char *s, size_t *n)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, n);
    CHECK(f);
    put(f, s);
    fclose(f);
    return buf;
}

static int hex(char c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* HTML, URL and gnuplot escapes of s (len bytes, no NUL inside). */
static void check_html_url_gnuplot(const char *s, size_t len)
{
    size_t n;
    (void)len;
    /* HTML: no < > " ' and no control character but tab, CR, LF; every
     * & starts an entity. */
    char *h = written(esc_html, s, &n);
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)h[i];
        CHECK(!strchr("<>\"'", c) || !c);
        CHECK(c >= 0x20 || c == '\t' || c == '\n' || c == '\r');
        if (c == '&')
            CHECK(strncmp(h + i, "&lt;", 4) == 0 || strncmp(h + i, "&gt;", 4) == 0 ||
                  strncmp(h + i, "&amp;", 5) == 0 || strncmp(h + i, "&quot;", 6) == 0 ||
                  strncmp(h + i, "&#39;", 5) == 0 || strncmp(h + i, "&#xFFFD;", 8) == 0);
    }
    free(h);

    /* URL: only unreserved bytes and %XX, decoding to the input; the
     * buffer form agrees with the stream form. */
    char *u = written(esc_url, s, &n);
    size_t k = 0;
    for (size_t i = 0; i < n; i++, k++) {
        if (u[i] == '%') {
            CHECK(i + 2 < n);
            int a = hex(u[i + 1]), b = hex(u[i + 2]);
            CHECK(a >= 0 && b >= 0 && (char)(a * 16 + b) == s[k]);
            i += 2;
        } else {
            CHECK(strchr("-._~", u[i]) || (u[i] >= 'A' && u[i] <= 'Z') ||
                  (u[i] >= 'a' && u[i] <= 'z') || (u[i] >= '0' && u[i] <= '9'));
            CHECK(u[i] == s[k]);
        }
    }
    CHECK(k == len);
    char *ub = malloc(n + 1);
    CHECK(ub && esc_url_to(ub, n + 1, s) == 0 && strcmp(ub, u) == 0);
    free(ub);
    free(u);

    /* gnuplot: '...' with every inner quote doubled and no control byte,
     * reading back as the input with control bytes as '?'. */
    char *g = written(esc_gnuplot, s, &n);
    CHECK(n >= 2 && g[0] == '\'' && g[n - 1] == '\'');
    k = 0;
    for (size_t i = 1; i + 1 < n; i++, k++) {
        unsigned char c = (unsigned char)g[i];
        CHECK(c >= 0x20 && c != 0x7f);
        if (c == '\'') {
            CHECK(g[i + 1] == '\'' && i + 2 < n);
            i++;
        }
        unsigned char want = (unsigned char)s[k];
        CHECK(c == (want < 0x20 || want == 0x7f ? '?' : want));
    }
    CHECK(k == len);
    free(g);
}

/* The shell word and the CSV field of s (len bytes, no NUL inside). */
static void check_shell_csv(const char *s, size_t len)
{
    size_t n;
    (void)len;
    /* Shell: one word that a POSIX shell reads back as the input. */
    size_t cap = 4 * len + 3;
    char *w = malloc(cap);
    CHECK(w && esc_shell(w, cap, s) == 0);
    if (w[0] == '\'') {
        char *back = malloc(len + 1);
        size_t b = 0, i = 0, wl = strlen(w);
        CHECK(back);
        while (i < wl) {
            CHECK(w[i] == '\'');
            for (i++; i < wl && w[i] != '\''; i++)
                back[b++] = w[i];
            CHECK(i < wl); /* closed */
            i++;
            if (i < wl) { /* \' then a new quoted part */
                CHECK(w[i] == '\\' && w[i + 1] == '\'');
                back[b++] = '\'';
                i += 2;
            }
        }
        back[b] = '\0';
        CHECK(strcmp(back, s) == 0);
        free(back);
    } else {
        CHECK(strcmp(w, s) == 0 && len > 0);
        for (size_t i = 0; i < len; i++)
            CHECK(!strchr(" \t\n'\"\\$`;&|<>()*?[]#~{}!", s[i]));
    }
    free(w);

    /* CSV: one RFC 4180 field reading back as the input, or as ' + input
     * where a spreadsheet would take it for a formula. */
    char *c = written(esc_csv, s, &n);
    char *field = malloc(n + 2);
    CHECK(field);
    size_t fl = 0;
    if (n && c[0] == '"') {
        size_t i = 1;
        for (; i < n; i++) {
            if (c[i] == '"') {
                if (i + 1 < n && c[i + 1] == '"')
                    field[fl++] = '"', i++;
                else
                    break;
            } else {
                field[fl++] = c[i];
            }
        }
        CHECK(i == n - 1); /* the closing quote ends the field */
    } else {
        for (size_t i = 0; i < n; i++) {
            CHECK(!strchr(",\"\r\n", c[i]));
            field[fl++] = c[i];
        }
    }
    field[fl] = '\0';
    int formula = len && strchr("=+-@\t\r", s[0]);
    CHECK(formula ? field[0] == '\'' && strcmp(field + 1, s) == 0 : strcmp(field, s) == 0);
    free(field);
    free(c);
}

/* The file stem, the terminal line and the Markdown cell of s (len bytes, no NUL inside). */
static void check_stem_terminal_markdown(const char *s, size_t len)
{
    size_t n;
    (void)len;
    /* A file stem: plain bytes and '.', never empty. */
    char stem[64];
    esc_file_stem(stem, sizeof stem, s, 7);
    CHECK(stem[0]);
    for (const char *p = stem; *p; p++)
        CHECK(strchr("-_.", *p) || (*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') ||
              (*p >= '0' && *p <= '9'));
    /* A terminal or a CI log: no control byte but tab, and the input read
     * back from its \\ and \\xNN escapes. */
    char *t = written(esc_terminal, s, &n);
    size_t k = 0;
    for (size_t i = 0; i < n; i++, k++) {
        unsigned char c = (unsigned char)t[i];
        CHECK((c >= 0x20 && c != 0x7f) || c == '\t');
        if (c == '\\') {
            CHECK(i + 1 < n);
            if (t[i + 1] == '\\') {
                CHECK(s[k] == '\\');
                i++;
            } else {
                CHECK(t[i + 1] == 'x' && i + 3 < n);
                int a = hex(t[i + 2]), b = hex(t[i + 3]);
                CHECK(a >= 0 && b >= 0 && (char)(a * 16 + b) == s[k]);
                i += 3;
            }
        } else {
            CHECK(c == (unsigned char)s[k]);
        }
    }
    CHECK(k == len);
    free(t);

    /* A Markdown table cell: no control byte, no raw < or >, and every |
     * (which would end the cell) escaped. */
    char *md = written(esc_markdown_cell, s, &n);
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)md[i];
        CHECK(c >= 0x20 && c != 0x7f && c != '<' && c != '>');
        if (c == '|') {
            size_t bs = 0;
            for (size_t j = i; j > 0 && md[j - 1] == '\\'; j--)
                bs++;
            CHECK(bs % 2 == 1); /* preceded by an odd run of backslashes: escaped */
        }
    }
    free(md);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* A C string: the input up to its first NUL. */
    char *s = malloc(size + 1);
    CHECK(s);
    memcpy(s, data, size);
    s[size] = '\0';
    size_t len = strlen(s);

    check_html_url_gnuplot(s, len);
    check_shell_csv(s, len);
    check_stem_terminal_markdown(s, len);
    free(s);
    return 0;
}
