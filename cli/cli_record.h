/* cli_record: the reader of a record (an image's ssaoval.reproduce), what
 * `ssaoval reproduce` re-runs. A record is input from someone else: its
 * words are split as esc_shell writes them and no other shell syntax is
 * taken, the words that name outputs are dropped, and the work it asks for
 * is counted (every pass of it) against a cap before anything runs. The
 * flags themselves are matched exactly by the subcommand that parses them
 * (cli_getopt_long): no abbreviation reaches a renderer. Fuzzed by
 * fuzz/fuzz_record.c. */
#ifndef CLI_RECORD_H
#define CLI_RECORD_H

#include "ao_error.h"

/* The most words a record may have. */
#define MAX_WORDS 96

/* Splits buf (a copy of the record, modified) into words: -1 when it holds
 * syntax esc_shell never writes, an unclosed quote, or over max words. */
int cli_record_words(char *buf, char **words, int max);
/* Drops the output and timing flags of args[0..n) (args[0] the
 * subcommand) in place and checks the work; the new count, or -1 with err
 * naming file. */
int cli_record_filter(char **args, int n, const char *file, ao_error *err);

#endif
