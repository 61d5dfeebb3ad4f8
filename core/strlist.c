#include "strlist.h"

#include <string.h>

int strlist_has(const char *list, const char *name)
{
    if (!list || !list[0])
        return 1;
    size_t n = strlen(name);
    for (const char *p = list; (p = strstr(p, name)); p += n)
        if ((p == list || p[-1] == ',') && (p[n] == ',' || p[n] == '\0'))
            return 1;
    return 0;
}
