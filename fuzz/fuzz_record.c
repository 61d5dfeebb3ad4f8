/* The record reader (ssaoval reproduce's ssaoval.reproduce) on arbitrary
 * text: it never takes more words than it has room for, none of the
 * dropped output flags survives the filter, and every refusal is one
 * line. */
#include <stdlib.h>
#include <string.h>

#include "cli_record.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    if (!text || strlen(text) >= 8192) {
        free(text);
        return 0;
    }
    char *words[MAX_WORDS + 4];
    int n = cli_record_words(text, words, MAX_WORDS);
    if (n > MAX_WORDS)
        __builtin_trap();
    if (n >= 1) {
        ao_error err = {0};
        int w = cli_record_filter(words, n, "fuzz.exr", &err);
        if (w < 0 && (!err.code || !err.msg[0] || strchr(err.msg, '\n')))
            __builtin_trap();
        static const char *const dropped[] = {"-o", "--output", "--png", "--phong-png", "--repeat"};
        for (int i = 0; i < w; i++)
            for (size_t k = 0; k < sizeof dropped / sizeof *dropped; k++) {
                size_t len = strlen(dropped[k]);
                if (strncmp(words[i], dropped[k], len) == 0 && (!words[i][len] || words[i][len] == '='))
                    __builtin_trap(); /* an output a record chose would be written */
            }
    }
    free(text);
    return 0;
}
