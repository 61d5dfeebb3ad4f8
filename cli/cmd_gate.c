#include "cli.h"
int cmd_gate(int argc, char **argv) { (void)argc; (void)argv; return 1; }
