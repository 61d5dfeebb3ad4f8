/* meta_keys: the header keys' strings (meta_keys.h). */
#include "meta_keys.h"

#define META_DEFINE(id, key, what) const char META_##id[] = "ssaoval." key;
META_KEYS(META_DEFINE)
#undef META_DEFINE
