#include "strlist.h"

#include <string.h>

int strlist_has(const char *list, const char *name)
{
    if (!list || !list[0])
        return 1;
    size_t n = strlen(name);
    if (n == 0) /* no name is in a list (and strstr would find "" forever) */
        return 0;
    for (const char *p = list; (p = strstr(p, name)); p += n)
        if ((p == list || p[-1] == ',') && (p[n] == ',' || p[n] == '\0'))
            return 1;
    return 0;
}
