/* result_keys: the results' keys' strings (result_keys.h). */
#include "result_keys.h"

#define ROW_DEFINE(id, key, what) const char ROW_##id[] = key;
#define RESULTS_DEFINE(id, key, what) const char RESULTS_##id[] = key;
ROW_KEYS(ROW_DEFINE)
RESULTS_KEYS(RESULTS_DEFINE)
#undef ROW_DEFINE
#undef RESULTS_DEFINE
