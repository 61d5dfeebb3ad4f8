/* escape: a string from outside (a scene or view name, a path, a glTF's
 * extras, a sweep's description) written into a file another program
 * reads as code or as structure. Each writer quotes for exactly one
 * context, so that the string can only ever be data there:
 *
 *   esc_html      HTML text and double-quoted attribute values
 *   esc_url       one component of a relative URL (percent-encoding)
 *   esc_gnuplot   a single-quoted gnuplot string
 *   esc_shell     one POSIX shell word (single-quoted)
 *   esc_csv       one RFC 4180 field, with spreadsheet formulas disarmed
 *   esc_markdown_cell  one cell of a Markdown table
 *   esc_terminal  a terminal line or a CI log's
 *
 * Control characters other than tab and newline have no place in any of
 * these outputs: the writers that cannot carry them (gnuplot, shell, URL)
 * never drop them silently: they are written as '?', or percent-encoded. */
#ifndef ESCAPE_H
#define ESCAPE_H

#include <stddef.h>
#include <stdio.h>

/* &, <, >, " and ' as entities: safe in text and in quoted attributes,
 * of HTML and of XML (JUnit); control characters but tab, CR and LF,
 * which XML forbids, as U+FFFD. */
void esc_html(FILE *f, const char *s);
/* Every byte but A-Z a-z 0-9 - . _ ~ as %XX; safe inside href/src
 * (one path component: a '/' is encoded too). */
void esc_url(FILE *f, const char *s);
/* The same into out (size bytes); returns 0, or -1 when it does not fit
 * (out then holds as much as fits of whole escapes). */
int esc_url_to(char *out, size_t size, const char *s);
/* A relative path as a URL: each component as esc_url writes it, the '/'
 * between them kept (an image's src, a Markdown image). */
void esc_url_path(FILE *f, const char *path);
/* ' doubled (gnuplot's only escape inside '...'); control characters,
 * which would end the command, as '?'. Writes the quotes too. */
void esc_gnuplot(FILE *f, const char *s);
/* Into out (size bytes): 'S' with each ' as '\'' (the quote closed,
 * escaped and reopened). Returns 0, or -1 when it does not fit (out then
 * holds ''). A plain word of [A-Za-z0-9_./,=:+-] is left unquoted. */
int esc_shell(char *out, size_t size, const char *s);
/* A CSV field: quoted when it holds , " CR or LF (a " doubled), and
 * prefixed with ' when it starts with = + - @ tab or CR, which a
 * spreadsheet would otherwise take for a formula (OWASP's advice). */
void esc_csv(FILE *f, const char *s);
/* A Markdown table cell (a CI job page): | \ ` * _ [ ] < > & escaped, so
 * that the text can end no cell, start no markup and open no HTML; CR,
 * LF and other control characters as a space. */
void esc_markdown_cell(FILE *f, const char *s);
/* Text for a terminal or a CI log: control characters (ESC, CR, BEL, DEL,
 * ...) as \xNN, so that a name from a file can move no cursor, clear no
 * line and start no "::error::" workflow command on a line of its own; a
 * backslash as \\. Tab and printable bytes (UTF-8 too) as they are. */
void esc_terminal(FILE *f, const char *s);
/* 1 when s is non-empty and every byte is A-Z a-z 0-9 - or _: a name
 * that is the same as a file name, a URL component, an HTML id and a
 * gnuplot string. */
int esc_is_plain(const char *s);
/* A file-name stem for s: s itself when plain, else its bytes with every
 * other one as '_', then ".N": a '.' never stands in a scene name, so the
 * stem can collide with no other scene's. */
void esc_file_stem(char *out, size_t size, const char *s, int n);

#endif
