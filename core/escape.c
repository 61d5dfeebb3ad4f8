#include "escape.h"

#include <string.h>

void esc_html(FILE *f, const char *s)
{
    for (; *s; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default:
            /* Control characters are not allowed in XML 1.0 at all. */
            if ((unsigned char)*s < 0x20 && *s != '\t' && *s != '\n' && *s != '\r')
                fputs("&#xFFFD;", f);
            else
                fputc(*s, f);
        }
}

static int url_plain(unsigned char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '-' || c == '.' || c == '_' || c == '~';
}

void esc_url(FILE *f, const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (url_plain(*c))
            fputc(*c, f);
        else
            fprintf(f, "%%%02X", *c);
}

void esc_url_path(FILE *f, const char *path)
{
    for (const unsigned char *c = (const unsigned char *)path; *c; c++)
        if (url_plain(*c) || *c == '/')
            fputc(*c, f);
        else
            fprintf(f, "%%%02X", *c);
}

int esc_url_to(char *out, size_t size, const char *s)
{
    size_t n = 0;
    if (!size)
        return -1;
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        int w = url_plain(*c) ? 1 : 3;
        if (n + (size_t)w >= size) {
            out[n] = '\0';
            return -1;
        }
        if (w == 1)
            out[n] = (char)*c;
        else
            snprintf(out + n, 4, "%%%02X", *c);
        n += (size_t)w;
    }
    out[n] = '\0';
    return 0;
}

void esc_gnuplot(FILE *f, const char *s)
{
    fputc('\'', f);
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if (*c == '\'')
            fputs("''", f);
        else if (*c < 0x20 || *c == 0x7f)
            fputc('?', f);
        else
            fputc(*c, f);
    }
    fputc('\'', f);
}

static int shell_plain(unsigned char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           strchr("_./,=:+-", c) != NULL;
}

int esc_shell(char *out, size_t size, const char *s)
{
    size_t n = 0, len = strlen(s);
    int plain = len > 0 && s[0] != '-' && s[0] != '=';
    for (size_t i = 0; plain && i < len; i++)
        plain = shell_plain((unsigned char)s[i]);
    if (plain) {
        if (len + 1 > size)
            goto too_long;
        memcpy(out, s, len + 1);
        return 0;
    }
    if (size < 3)
        goto too_long;
    out[n++] = '\'';
    for (size_t i = 0; i < len; i++) {
        if (s[i] == '\'') {
            if (n + 4 >= size)
                goto too_long;
            memcpy(out + n, "'\\''", 4);
            n += 4;
        } else {
            if (n + 1 >= size)
                goto too_long;
            out[n++] = s[i];
        }
    }
    if (n + 2 > size)
        goto too_long;
    out[n++] = '\'';
    out[n] = '\0';
    return 0;
too_long:
    if (size >= 3)
        memcpy(out, "''", 3);
    else if (size)
        out[0] = '\0';
    return -1;
}

void esc_csv(FILE *f, const char *s)
{
    int formula = s[0] && strchr("=+-@\t\r", s[0]) != NULL;
    int quote = formula || strpbrk(s, ",\"\r\n") != NULL;
    if (quote)
        fputc('"', f);
    if (formula)
        fputc('\'', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    if (quote)
        fputc('"', f);
}

void esc_markdown_cell(FILE *f, const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if (*c < 0x20 || *c == 0x7f)
            fputc(' ', f);
        else if (*c == '<')
            fputs("&lt;", f);
        else if (*c == '>')
            fputs("&gt;", f);
        else if (*c == '&')
            fputs("&amp;", f);
        else if (strchr("|\\`*_[]", *c))
            fputc('\\', f), fputc(*c, f);
        else
            fputc(*c, f);
    }
}

void esc_terminal(FILE *f, const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if ((*c < 0x20 && *c != '\t') || *c == 0x7f)
            fprintf(f, "\\x%02X", *c);
        else if (*c == '\\')
            fputs("\\\\", f);
        else
            fputc(*c, f);
    }
}

int esc_is_plain(const char *s)
{
    if (!s[0])
        return 0;
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (!((*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') ||
              (*c >= '0' && *c <= '9') || *c == '-' || *c == '_'))
            return 0;
    return 1;
}

void esc_file_stem(char *out, size_t size, const char *s, int n)
{
    if (esc_is_plain(s)) {
        snprintf(out, size, "%s", s);
        return;
    }
    size_t k = 0;
    for (const unsigned char *c = (const unsigned char *)s; *c && k + 1 < size && k < 48; c++) {
        char one[2] = {(char)*c, 0};
        out[k++] = esc_is_plain(one) ? (char)*c : '_';
    }
    if (size)
        out[k < size ? k : size - 1] = '\0';
    snprintf(out + strlen(out), size - strlen(out), ".%d", n);
}
