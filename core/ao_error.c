#include "ao_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Messages are one line: a library's message, or a name from a file, with
 * a newline is folded. */
static void fold(char *msg)
{
    for (char *p = msg; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
}

void ao_error_set(ao_error *err, int code, const char *fmt, ...)
{
    if (!err || err->code != AO_OK)
        return;
    err->code = code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    fold(err->msg);
}

void ao_error_add(ao_error *err, int code, const char *fmt, ...)
{
    if (!err)
        return;
    char buf[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (err->code == AO_OK) {
        ao_error_set(err, code, "%s", buf);
        return;
    }
    size_t len = strlen(err->msg);
    snprintf(err->msg + len, sizeof err->msg - len, "; %s", buf);
    fold(err->msg); /* the second problem's names too (a key with a newline) */
}

void ao_error_prefix(ao_error *err, const char *fmt, ...)
{
    if (!err || err->code == AO_OK)
        return;
    char prefix[256], old[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    snprintf(err->msg, sizeof err->msg, "%s%s", prefix, old);
    fold(err->msg);
}
