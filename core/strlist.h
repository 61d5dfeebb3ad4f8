/* strlist: comma-separated name lists, as scene declarations hold them
 * ("kernel,radius,noise"). */
#ifndef STRLIST_H
#define STRLIST_H

/* 1 when name is one of list's items; an empty list holds every name. */
int strlist_has(const char *list, const char *name);

#endif
